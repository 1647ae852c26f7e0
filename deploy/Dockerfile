# The Foos image: Debian 12 with the project installed and built by deploy/setup.sh, the
# programs of build/bin on PATH. Built by docker-compose.yml with the repository as context:
#   docker build -f deploy/Dockerfile -t foos .
#   docker run --rm --network host --ipc host foos foos-sim --help
FROM debian:bookworm

WORKDIR /foos
COPY . /foos
# A build/ or out/ copied from the host belongs to other paths (its CMake cache would refuse
# /foos as the source folder), so the image builds afresh.
RUN rm -rf build out \
 && ./deploy/setup.sh \
 && rm -rf /var/lib/apt/lists/*

ENV PATH=/foos/build/bin:$PATH
CMD ["foos", "--help"]
