# Paper 001, 5.2: forward passing (passer, opponent, receiver), discrete actions, 6 hidden layers
# of 256 (two controlled rods plus the opponent's), 60 M decision steps, with the paper's
# five-lesson curriculum (its lessons 1-5 are our 0-4): no opponent, opponent in the straight
# pass's way, stationary opponent at random, oscillating opponent, all four opponents. The paper
# gives no thresholds; ours are our choice and use the training progress (steps / max_steps),
# which needs no knowledge of the pass's reward scale. Lesson 1 (the angled pass past a blocker)
# gets a quarter of the steps: alone, it takes about 3 M steps to learn (docs/results.md, Fig. 8).
# forward_pass_naive.yaml is the same run trained on the last lesson only.
behaviors:
  forward_pass_discrete:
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
  # A missed catch costs 1.5 (default 2): with -2, a pass past the opponent that the receiver
  # misses (+1 +1 -2) paid what a block does (+1 -1), and lesson 1 taught no angled pass
  # (success 0.01 at 2.2 M steps, blocked 0.76; with -1.5 0.625 and 0; docs/results.md, Fig. 8).
  pass_rewards: {missed_catch: -1.5}
  num_envs: 64
  seed: 1
environment_parameters:
  lesson:
    curriculum:
      - name: no opponent
        completion_criteria: {measure: progress, behavior: forward_pass_discrete,
                              threshold: 0.1, min_lesson_length: 100}
        value: 0
      - name: opponent blocks the straight pass
        completion_criteria: {measure: progress, behavior: forward_pass_discrete,
                              threshold: 0.35, min_lesson_length: 100}
        value: 1
      - name: stationary opponent at random
        completion_criteria: {measure: progress, behavior: forward_pass_discrete,
                              threshold: 0.45, min_lesson_length: 100}
        value: 2
      - name: oscillating opponent
        completion_criteria: {measure: progress, behavior: forward_pass_discrete,
                              threshold: 0.6, min_lesson_length: 100}
        value: 3
      - name: all opponents
        value: 4
