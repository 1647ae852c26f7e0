# A trained forward-passing policy against a rule-based opponent, over DDS, every service its own
# process (two independent players, each through its own side's control):
#   ./build/bin/foos up deploy/clusters/agent-forward-pass.yaml [--realtime] [--set OPPONENT=deceptive ...]
# foos-agent plays home: the midfield passes, the attack receives. foos-opponent drives the away
# midfield with one of the paper's policies (oscillating, tracking, biased_random, deceptive),
# the same code as the training task's opponent. The agent sets up each episode itself: it
# resets the table (sim_control reset) to the forward-pass task's start (the ball at rest at the
# passer, the opponent's rod where the task puts it) at the start and whenever the ball leaves
# play, gets stuck, goes behind the passer or past the receiver's reach, or EPISODE_S passed.
# The run ends after DURATION_S of table time; the recording is in
# ${OUT}/agent-forward-pass-${TABLE_ID}.rec (`foos render` makes a video of it).
cluster:
  name: agent-forward-pass
  vars:
    TABLE_ID: table-1
    # The table's mechanical errors; every process must agree on it.
    SEED: "0"
    OPPONENT: tracking
    OPPONENT_SEED: "1"
    # Trained policies are committed as learning/policies/<task>_<action space>.pb.
    POLICY: "${FOOS_ROOT}/learning/policies/forward_pass_discrete.pb"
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
    # In lockstep it steps once both controls and both players have registered (the agent's
    # resets reach it) and the recorder and the players read its table state.
    - name: sim
      command: ["${FOOS_BIN}/foos-sim", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--clock", "${CLOCK}", "--duration-s", "${DURATION_S}",
                "--wait-agents", "2", "--wait-players", "2", "--wait-readers", "3"]
      main: true
    - name: recorder
      command: ["${FOOS_BIN}/foos-recorder", "--table-id", "${TABLE_ID}",
                "--out", "${OUT}/agent-forward-pass-${TABLE_ID}.rec"]
      restart: never
    - name: control-home
      command: ["${FOOS_BIN}/foos-control", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "home"]
      depends_on: [sim]
    - name: control-away
      command: ["${FOOS_BIN}/foos-control", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "away"]
      depends_on: [sim]
    - name: opponent
      command: ["${FOOS_BIN}/foos-opponent", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "away", "--rod", "midfield", "--player", "${OPPONENT}",
                "--player-seed", "${OPPONENT_SEED}",
                "--wait-command-readers", "2"]
      depends_on: [control-away]
    # A policy file that does not load ends it with status 2 and the file's name: not restarted.
    - name: agent
      command: ["${FOOS_BIN}/foos-agent", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "home", "--policy", "${POLICY}", "--opponent", "${OPPONENT}",
                "--lesson", "4",
                "--reset-episodes", "--episode-seed", "${EPISODE_SEED}",
                "--episode-s", "${EPISODE_S}",
                "--wait-command-readers", "2"]
      depends_on: [control-home]
      restart: never
