# Star-Kick's lock and slide-kick learned on the simulated table over DDS (paper 000,
# docs/starkick.md), every service its own process:
#   ./build/bin/foos up deploy/clusters/starkick.yaml [--set TRIALS=100 --set SEED=3 ...]
# foos-starkick sets each trial up itself (a sim_control reset: the rods raised but home.attack,
# waiting at the lock learner's angle, and away.goalie blocking the lane; the ball passed from
# the midfield), turns the figure down onto the ball, and after a lock plays the slide-kick's
# primitives through the home control. It appends a row per trial to ${OUT}/starkick-trials.csv
# and saves what it learned to STATE after each trial; the next run continues from STATE
# (delete it to start afresh). The run ends after TRIALS trials (foos-starkick is the main
# process); the recording is ${OUT}/starkick-${TABLE_ID}.rec (`foos render` makes a video).
cluster:
  name: starkick
  vars:
    TABLE_ID: table-1
    # The table's mechanical errors (deploy/tables/starkick.yaml's ranges, drawn from SEED);
    # every process must agree on both.
    SEED: "1"
    TABLE: "${FOOS_ROOT}/deploy/tables/starkick.yaml"
    TRIALS: "20"
    STATE: "${OUT}/starkick-${TABLE_ID}-learned.pb"
    CSV: "${OUT}/starkick-${TABLE_ID}-trials.csv"
    DEMO: "${FOOS_ROOT}/learning/demos/slide_kick_synth.pb"
    PASS_SEED: "1"
    # truth: table_state's ball; vision: foos/ball (add foos-vision and a camera to the sim).
    BALL: truth
    # 5 ms ticks, a decision every tick: the learner acts at the 200 fps camera's rate, as the
    # in-process experiment does.
    TICK_STEPS: "5"
    DDS_PROFILE: "${FOOS_ROOT}/deploy/dds/localhost.xml"
  env:
    FASTDDS_DEFAULT_PROFILES_FILE: "${DDS_PROFILE}"
    # Real time turns on DEADLINE on the state and command topics (docs/spec.md 4).
    FOOS_CLOCK: "${CLOCK}"
  processes:
    # In lockstep it steps once the control has registered and the recorder and the learner
    # read its table state.
    - name: sim
      command: ["${FOOS_BIN}/foos-sim", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--table", "${TABLE}", "--clock", "${CLOCK}", "--tick-steps", "${TICK_STEPS}",
                "--decision-ticks", "1", "--wait-agents", "1", "--wait-players", "1",
                "--wait-readers", "2"]
    - name: recorder
      command: ["${FOOS_BIN}/foos-recorder", "--table-id", "${TABLE_ID}",
                "--out", "${OUT}/starkick-${TABLE_ID}.rec"]
      restart: never
    - name: control
      command: ["${FOOS_BIN}/foos-control", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--table", "${TABLE}", "--side", "home"]
      depends_on: [sim]
    # A demonstration or state file that does not load ends it with status 2 and the file's
    # name: not restarted.
    - name: starkick
      command: ["${FOOS_BIN}/foos-starkick", "--table-id", "${TABLE_ID}", "--seed", "${SEED}",
                "--table", "${TABLE}", "--tick-steps", "${TICK_STEPS}", "--decision-ticks", "1",
                "--trials", "${TRIALS}", "--state", "${STATE}", "--csv", "${CSV}",
                "--demo", "${DEMO}", "--pass-seed", "${PASS_SEED}", "--ball", "${BALL}"]
      depends_on: [control]
      restart: never
      main: true
