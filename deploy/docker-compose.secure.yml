# The match of docker-compose.yml with DDS Security: every service runs as its own identity from
# the security folder (deploy/security/make-certs.sh makes it; docs/threat-model.md):
#   ./deploy/security/make-certs.sh out/security
#   docker-compose -f deploy/docker-compose.yml -f deploy/docker-compose.secure.yml up \
#     --build --exit-code-from referee
# SECURITY_DIR chooses another folder (a path on the host, relative to deploy/). The folder is
# mounted read-only; the services' other volumes (out/) stay as docker-compose.yml has them.
version: "3.8"

x-secure: &secure
  environment:
    FOOS_SECURITY_DIR: /foos/security
  volumes:
    - "${SECURITY_DIR:-../out/security}:/foos/security:ro"

services:
  sim: *secure
  recorder: *secure
  control-home: *secure
  control-away: *secure
  player-home: *secure
  player-away: *secure
  referee: *secure
