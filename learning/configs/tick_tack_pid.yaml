# Paper 001, 5.1: tick-tacking with the continuous action space (Gaussian lateral and rotation
# targets reached through the rods' PID), same network and step budget as the discrete agent.
behaviors:
  tick_tack_pid:
    trainer_type: ppo
    hyperparameters:
      batch_size: 2048       # continuous PPO: 512 - 5120
      buffer_size: 20480
      learning_rate: 3.0e-4
      learning_rate_schedule: linear
      beta: 5.0e-3
      epsilon: 0.2
      lambd: 0.95
      num_epoch: 3
    network_settings:
      hidden_units: 256      # paper
      num_layers: 4          # paper
      normalize: true
    reward_signals:
      extrinsic:
        gamma: 0.99
        strength: 1.0
    max_steps: 15.0e6        # paper
    time_horizon: 128
    summary_freq: 100000
    checkpoint_interval: 500000
    keep_checkpoints: 5
foos:
  task: tick_tack
  action_space: continuous
  activation: tanh
  num_envs: 64
  threads: 0
  seed: 1
  results_dir: results
