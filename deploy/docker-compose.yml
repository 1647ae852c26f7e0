# The simulated match of deploy/clusters/match.yaml as containers, one per process, with the same
# flags and defaults (tests/launcher/test_deploy.cpp holds the two together):
#   docker-compose -f deploy/docker-compose.yml up --build --exit-code-from referee
# --exit-code-from ends the run when the referee ends, as the cluster's main process does.
# Change a default from the shell: CLOCK=realtime TABLE_ID=table-2 docker-compose ... (the same
# names as the cluster's vars; DDS_PROFILE is a path inside the image, /foos/deploy/dds/...).
# Host network and host IPC: Fast DDS finds its peers as on one machine (and can use shared
# memory: DDS_PROFILE=/foos/deploy/dds/localhost-shm.xml).
version: "3.8"

x-foos: &foos
  image: foos:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  network_mode: host
  ipc: host
  init: true  # a tiny init as PID 1 passes SIGTERM on and reaps
  working_dir: /foos
  environment:
    FASTDDS_DEFAULT_PROFILES_FILE: "${DDS_PROFILE:-/foos/deploy/dds/localhost.xml}"
    FOOS_CLOCK: "${CLOCK:-lockstep}"  # real time turns on DEADLINE (docs/spec.md 4)

services:
  sim:
    <<: *foos
    command: ["foos-sim", "--table-id", "${TABLE_ID:-table-1}", "--seed", "${SEED:-0}",
              "--clock", "${CLOCK:-lockstep}",
              "--refereed", "--wait-agents", "3", "--wait-players", "2",
                "--wait-readers", "4",
              "--state-file", "out/sim-${TABLE_ID:-table-1}.state"]
    restart: on-failure  # it resumes from its state file
    volumes:
      - "${OUT:-../out}:/foos/out"  # its state file, to resume from after a crash

  recorder:
    <<: *foos
    command: ["foos-recorder", "--table-id", "${TABLE_ID:-table-1}",
              "--out", "out/match-${TABLE_ID:-table-1}.rec"]
    restart: on-failure  # it appends a segment to the file it left
    volumes:
      - "${OUT:-../out}:/foos/out"  # the recording lands in the repository's out/

  control-home:
    <<: *foos
    command: ["foos-control", "--table-id", "${TABLE_ID:-table-1}", "--seed", "${SEED:-0}",
              "--side", "home"]
    depends_on: [sim]

  control-away:
    <<: *foos
    command: ["foos-control", "--table-id", "${TABLE_ID:-table-1}", "--seed", "${SEED:-0}",
              "--side", "away"]
    depends_on: [sim]

  player-home:
    <<: *foos
    command: ["foos-opponent", "--table-id", "${TABLE_ID:-table-1}", "--seed", "${SEED:-0}",
              "--side", "home",
              "--player", "classic", "--skill", "${HOME_SKILL:-strong}",
              "--wait-command-readers", "2"]
    depends_on: [control-home]

  player-away:
    <<: *foos
    command: ["foos-opponent", "--table-id", "${TABLE_ID:-table-1}", "--seed", "${SEED:-0}",
              "--side", "away",
              "--player", "classic", "--skill", "${AWAY_SKILL:-weak}",
              "--wait-command-readers", "2"]
    depends_on: [control-away]

  referee:
    <<: *foos
    command: ["foos-referee", "--table-id", "${TABLE_ID:-table-1}", "--seed", "${SEED:-0}",
              "--first-to", "${FIRST_TO:-5}", "--time-limit-s", "${TIME_LIMIT_S:-300}",
              "--state-file", "out/referee-${TABLE_ID:-table-1}.state"]
    depends_on: [sim, player-home, player-away]
    restart: on-failure
    volumes:
      - "${OUT:-../out}:/foos/out"  # its state file survives a restart of the container
