# Paper 001, 5.2: dribbling (tick-tacks plus lateral passes to a requested figure pair),
# discrete actions, 4 hidden layers of 256, 40 M decision steps, with the paper's three-lesson
# curriculum (its lessons 1-3 are our 0-2). The paper gives no thresholds: ours are our choice,
# in episode return (+1 per tick-tack on the target pair, +3 per requested dribble, 800 steps):
# about two dribbles' and a dozen tick-tacks' worth before the target starts moving.
# dribble_naive.yaml is the same run trained on the last lesson only.
behaviors:
  dribble_discrete:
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
environment_parameters:
  lesson:
    curriculum:
      - name: fixed target
        completion_criteria:
          measure: reward
          behavior: dribble_discrete
          signal_smoothing: true
          min_lesson_length: 200
          threshold: 12.0        # our choice: a dribble (3) and ~9 tick-tacks per episode
        value: 0
      - name: target changed once
        completion_criteria:
          measure: reward
          behavior: dribble_discrete
          signal_smoothing: true
          min_lesson_length: 200
          threshold: 18.0        # our choice: both dribbles (6) and ~12 tick-tacks
        value: 1
      - name: target changed after every dribble
        value: 2
