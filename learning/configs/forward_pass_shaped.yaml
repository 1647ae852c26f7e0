# Paper 001, 5.3: the curriculum forward-pass agent of Fig. 8 (forward_pass_discrete.yaml, the
# fourth round: same network, budget, rewards and lessons) with reward shaping on: the movement
# penalty and the ball-stillness reward after the catch (learning/README.md, Tasks). Compared
# with it for Fig. 9 (docs/results.md).
behaviors:
  forward_pass_shaped:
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
  reward_shaping: true
  action_space: discrete
  # Rotation at half power (paper 001's power level dial): a full-power kick arrives at the
  # receiver at 3.93 m/s, beyond what any figure holds (docs/results.md, Fig. 8); at 0.5 it
  # arrives at 2.37 m/s and lesson 0 alone (4 M steps) succeeds 0.90 instead of 0.60.
  discrete_rotary_power: 0.5
  pass_rewards: {missed_catch: -1.5}
  num_envs: 64
  seed: 1
environment_parameters:
  lesson:
    curriculum:
      - name: no opponent
        completion_criteria: {measure: progress, behavior: forward_pass_shaped,
                              threshold: 0.1, min_lesson_length: 100}
        value: 0
      - name: opponent blocks the straight pass
        completion_criteria: {measure: progress, behavior: forward_pass_shaped,
                              threshold: 0.35, min_lesson_length: 100}
        value: 1
      - name: stationary opponent at random
        completion_criteria: {measure: progress, behavior: forward_pass_shaped,
                              threshold: 0.45, min_lesson_length: 100}
        value: 2
      - name: oscillating opponent
        completion_criteria: {measure: progress, behavior: forward_pass_shaped,
                              threshold: 0.6, min_lesson_length: 100}
        value: 3
      - name: all opponents
        value: 4
