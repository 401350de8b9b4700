# rstar: the planning server (and the client tool, for health checks and load tests).
#   docker build -f docker/Dockerfile -t rstar .
#   docker run --rm --cpus 2 rstar                 # rstar-server with 2 workers (the cgroup quota)
#   docker compose -f docker/compose.yaml up       # a server and a load-test client on one network
#
# The build stage runs the same setup script as the README (docker/dev.sh deps) and the same
# CMake build as CI; the runtime stage carries only the runtime libraries listed in
# docker/runtime-packages.txt (checked against the binaries by a test) and the binaries.

FROM debian:bookworm AS build
COPY docker/dev.sh /src/docker/dev.sh
RUN bash /src/docker/dev.sh deps && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DRSTAR_WERROR=ON \
      -DRSTAR_NATIVE=OFF -DRSTAR_BUILD_TESTS=OFF -DRSTAR_BUILD_BENCHMARKS=OFF \
 && cmake --build /build \
 && cmake --install /build --prefix /opt/rstar

FROM debian:bookworm-slim AS runtime
COPY docker/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update \
 && grep -v '^#' /tmp/runtime-packages.txt | xargs apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && useradd --system --uid 10001 --no-create-home rstar
COPY --from=build /opt/rstar /opt/rstar
COPY docker/cyclonedds.xml /etc/rstar/cyclonedds.xml
ENV PATH=/opt/rstar/bin:$PATH \
    CYCLONEDDS_URI=file:///etc/rstar/cyclonedds.xml
USER rstar
HEALTHCHECK --interval=10s --timeout=8s --start-period=5s --retries=3 \
  CMD ["rstar-client", "status", "--wait-ms", "5000"]
ENTRYPOINT ["rstar-server"]
