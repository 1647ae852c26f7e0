# A trained dribbling policy on the simulated table over DDS, every service its own process:
#   ./build/bin/foos up deploy/clusters/agent-dribble.yaml [--realtime] [--set LESSON=0 ...]
# foos-agent plays the policy for SIDE with its own rod commands through that side's control,
# and sets up each episode itself: it resets the table (sim_control reset) to the dribble task's
# episode start for LESSON (the ball at rest along the midfield rod, a requested pair of
# adjacent figures as the policy's extra input; lesson 0 keeps the pair, 1 changes it once, 2
# after every dribble) at the start and whenever the ball leaves the rod's reach or play, or
# EPISODE_S passed. The run ends after DURATION_S of table time; the recording is in
# ${OUT}/agent-dribble-${TABLE_ID}.rec (`foos render` makes a video of it).
cluster:
  name: agent-dribble
  vars:
    TABLE_ID: table-1
    # The table's mechanical errors; every process must agree on it.
    SEED: "0"
    SIDE: home
    # Trained policies are committed as learning/policies/<task>_<action space>.pb.
    POLICY: "${FOOS_ROOT}/learning/policies/dribble_discrete.pb"
    LESSON: "2"
    # Episode k starts as the task's reset(EPISODE_SEED + k), as in `foos eval --seed`.
    EPISODE_SEED: "1000"
    # Table time per episode; 0: the task's own (800 decisions of 20 ms).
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
                "--out", "${OUT}/agent-dribble-${TABLE_ID}.rec"]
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
                "--episode-s", "${EPISODE_S}", "--lesson", "${LESSON}",
                "--wait-command-readers", "2"]
      depends_on: [control]
      restart: never
