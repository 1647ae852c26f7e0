# Paper 001, 5.2: dribbling (tick-tacks plus lateral passes to a requested figure pair),
# discrete actions, 4 hidden layers of 256, 40 M decision steps, with the paper's three-lesson
# curriculum (its lessons 1-3 are our 0-2). The paper gives no thresholds: ours are our choice,
# on training progress (steps / max_steps), half the steps on the fixed target (the paper's
# "long period where tick-tacking greatly improves"), a quarter on each of the others. Mean-return
# thresholds of 12 then 18 were never reached in lesson 0 in 8 or 12 M steps (peak 11.91;
# docs/results.md, Fig. 7), so that curriculum taught nothing after its first lesson.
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
        completion_criteria: {measure: progress, behavior: dribble_discrete,
                              threshold: 0.5, min_lesson_length: 100}
        value: 0
      - name: target changed once
        completion_criteria: {measure: progress, behavior: dribble_discrete,
                              threshold: 0.75, min_lesson_length: 100}
        value: 1
      - name: target changed after every dribble
        value: 2
