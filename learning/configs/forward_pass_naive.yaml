# Paper 001, 5.2, the naive forward-passing agent: the same run as forward_pass_discrete.yaml
# (discrete actions, 6 hidden layers of 256, 60 M decision steps) without its curriculum, against
# all four rule-based opponents (the last lesson, the paper's lesson 5) throughout, for the
# curriculum-vs-naive comparison.
behaviors:
  forward_pass_naive:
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
      num_layers: 6          # paper
      normalize: true
    reward_signals:
      extrinsic:
        gamma: 0.995        # ML-Agents' top; the catch pays 100 decisions after the arrival
        strength: 1.0
    max_steps: 60.0e6        # paper
    time_horizon: 128
    summary_freq: 200000
    checkpoint_interval: 1000000
foos:
  task: forward_pass
  action_space: discrete
  # Rotation at half power (paper 001's power level dial): a full-power kick arrives at the
  # receiver at 3.93 m/s, beyond what any figure holds (docs/results.md, Fig. 8); at 0.5 it
  # arrives at 2.37 m/s and lesson 0 alone (4 M steps) succeeds 0.90 instead of 0.60.
  discrete_rotary_power: 0.5
  pass_rewards: {missed_catch: -1.5}   # as forward_pass_discrete.yaml
  num_envs: 64
  seed: 1
  lesson: 4                  # the curriculum's last lesson, from the start
