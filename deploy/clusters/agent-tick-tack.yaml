# A trained policy tick-tacking on the simulated table over DDS, every service its own process:
#   ./build/bin/foos up deploy/clusters/agent-tick-tack.yaml [--realtime] [--set POLICY=results/tick_tack_discrete/policy.pb ...]
# foos-agent plays the policy for SIDE with its own rod commands through that side's control,
# and sets up each episode itself: it resets the table (sim_control reset) to the task's episode
# start (the ball at rest along the midfield rod, the rod at a random position and angle) at the
# start and whenever the ball leaves the rod's reach or play, or EPISODE_S passed. The run ends
# after DURATION_S of table time (the simulator is the main process); the recording is in
# ${OUT}/agent-tick-tack-${TABLE_ID}.rec (`foos render` makes a video of it).
cluster:
  name: agent-tick-tack
  vars:
    TABLE_ID: table-1
    # The table's mechanical errors; every process must agree on it.
    SEED: "0"
    SIDE: home
    # Trained policies are committed as learning/policies/<task>_<action space>.pb.
    POLICY: "${FOOS_ROOT}/learning/policies/tick_tack_discrete.pb"
    # Episode k starts as the task's reset(EPISODE_SEED + k), as in `foos eval --seed`.
    EPISODE_SEED: "1000"
    # Table time per episode; 0: the task's own (500 decisions of 20 ms).
    EPISODE_S: "0"
    DURATION_S: "60"
    DDS_PROFILE: "${FOOS_ROOT}/deploy/dds/localhost.xml"
  env:
    FASTDDS_DEFAULT_PROFILES_FILE: "${DDS_PROFILE}"
    # Real time turns on DEADLINE on the state and command topics (docs/spec.md 4).
    FOOS_CLOCK: "${CLOCK}"
  processes:
    # In lockstep it steps once the control and the agent have registered (the agent's resets
    # reach it) and the recorder and the agent read its table state.
    - name: sim
      command: ["${FOOS_BIN}/foos-sim", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--clock", "${CLOCK}", "--duration-s", "${DURATION_S}",
                "--wait-agents", "1", "--wait-players", "1", "--wait-readers", "2"]
      main: true
    - name: recorder
      command: ["${FOOS_BIN}/foos-recorder", "--table-id", "${TABLE_ID}",
                "--out", "${OUT}/agent-tick-tack-${TABLE_ID}.rec"]
      restart: never
    - name: control
      command: ["${FOOS_BIN}/foos-control", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "${SIDE}"]
      depends_on: [sim]
    # A policy file that does not load ends it with status 2 and the file's name: not restarted.
    - name: agent
      command: ["${FOOS_BIN}/foos-agent", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "${SIDE}", "--policy", "${POLICY}",
                "--reset-episodes", "--episode-seed", "${EPISODE_SEED}",
                "--episode-s", "${EPISODE_S}",
                "--wait-command-readers", "2"]
      depends_on: [control]
      restart: never
