# Paper 001, 5.2, the naive dribbling agent: the same run as dribble_discrete.yaml (discrete
# actions, 4 hidden layers of 256, 40 M decision steps) without its curriculum, trained on the
# last lesson ("target changed after every dribble", the paper's lesson 3) throughout, for the
# curriculum-vs-naive comparison.
behaviors:
  dribble_naive:
    trainer_type: ppo
    hyperparameters:
      batch_size: 512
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
    max_steps: 40.0e6        # paper
    time_horizon: 128
    summary_freq: 200000
    checkpoint_interval: 1000000
foos:
  task: dribble
  action_space: discrete
  num_envs: 64
  seed: 1
  lesson: 2                  # the curriculum's last lesson, from the start
