# The match of match.yaml with vision in the loop: the simulator renders its camera under the
# table (vision/cameras/sim_below.yaml) onto foos/camera_frame, foos-vision tracks the ball
# and publishes foos/ball, and the players read the ball from there instead of ground truth
# (--ball vision; their code is the same). In lockstep the simulator also waits for the
# vision's ack of every tick with frames.
#   ./build/bin/foos up deploy/clusters/match-vision.yaml [--realtime] [--set CAMERA=...]
# The match ends when the referee does (first to FIRST_TO goals, or TIME_LIMIT_S of table time);
# the launcher then stops the rest. deploy/docker-compose.yml runs the same processes with the
# same flags as containers (a test holds the two together). Format: deploy/README.md.
cluster:
  name: match-vision
  vars:
    TABLE_ID: table-1
    # The table's mechanical errors and the referee's serves; every process must agree on it.
    SEED: "0"
    CAMERA: "${FOOS_ROOT}/vision/cameras/sim_below.yaml"
    FIRST_TO: "5"
    TIME_LIMIT_S: "300"
    HOME_SKILL: strong
    AWAY_SKILL: weak
    # One machine; --set DDS_PROFILE=deploy/dds/multihost.xml (or discovery-client.xml) for several.
    DDS_PROFILE: "${FOOS_ROOT}/deploy/dds/localhost.xml"
  env:
    FASTDDS_DEFAULT_PROFILES_FILE: "${DDS_PROFILE}"
    # Real time turns on DEADLINE on the state and command topics (docs/spec.md 4).
    FOOS_CLOCK: "${CLOCK}"
  processes:
    # In lockstep the simulator steps only once the two controls and the referee have
    # registered and the recorder, the players and the referee read its table state, so the
    # start order below is for readable logs, not for correctness.
    - name: sim
      command: ["${FOOS_BIN}/foos-sim", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--clock", "${CLOCK}",
                "--refereed", "--wait-agents", "4", "--wait-players", "2",
                "--wait-readers", "4",
                "--camera", "${CAMERA}", "--state-file", "${OUT}/sim-${TABLE_ID}.state"]
    # Started early so that it sees the match from the first tick. A crashed recorder is
    # restarted and appends a new segment to the file it left (the gap is reported).
    - name: recorder
      command: ["${FOOS_BIN}/foos-recorder", "--table-id", "${TABLE_ID}",
                "--out", "${OUT}/match-${TABLE_ID}.rec"]
    - name: vision
      command: ["${FOOS_BIN}/foos-vision", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--source", "dds", "--sim-camera", "${CAMERA}"]
      depends_on: [sim]
    - name: control-home
      command: ["${FOOS_BIN}/foos-control", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "home"]
      depends_on: [sim]
    - name: control-away
      command: ["${FOOS_BIN}/foos-control", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "away"]
      depends_on: [sim]
    - name: player-home
      command: ["${FOOS_BIN}/foos-opponent", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "home",
                "--player", "classic", "--skill", "${HOME_SKILL}", "--ball", "vision",
                "--wait-command-readers", "2"]
      depends_on: [control-home]
    - name: player-away
      command: ["${FOOS_BIN}/foos-opponent", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--side", "away",
                "--player", "classic", "--skill", "${AWAY_SKILL}", "--ball", "vision",
                "--wait-command-readers", "2"]
      depends_on: [control-away]
    # Last, and a moment later, so that the players are there when it serves. Its clean exit is
    # the match's end; a crash restarts it and it resumes the match from its state file (a
    # state file older than the simulator's run is ignored), the score from the simulator.
    - name: referee
      command: ["${FOOS_BIN}/foos-referee", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--first-to", "${FIRST_TO}", "--time-limit-s", "${TIME_LIMIT_S}",
                "--state-file", "${OUT}/referee-${TABLE_ID}.state"]
      main: true
      restart: on-failure
      start_delay_s: 1.0
