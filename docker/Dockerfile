# The pma images: a build stage that compiles the program and its .deb, and a small runtime stage with only the
# installed package and its runtime libraries. From the repository root:
#
#   podman build --pull=never --network=host -v "$HOME/.ccache:/ccache" -f docker/Dockerfile -t localhost/pma .
#   docker build -f docker/Dockerfile -t localhost/pma .
#
# The -v mount is optional: it hands the build stage a ccache directory that outlives it, so a rebuild after a
# small change compiles only what changed (docker/README.md). docker/Dockerfile.deb makes the same runtime image
# from a .deb built on the host, with no compiler in any image.
ARG BASE=docker.io/library/debian:bookworm

# A debootstrap-made base lists only bookworm main (Docker Hub's lists the updates too): add the security and point
# updates, so that the image is patched and its headers are those of an up-to-date host, as a shared ccache needs.
FROM ${BASE} AS debian
RUN if ! grep -rqs bookworm-security /etc/apt/sources.list /etc/apt/sources.list.d; then \
      printf '%s\n' 'deb http://deb.debian.org/debian bookworm-updates main' \
        'deb http://deb.debian.org/debian-security bookworm-security main' >>/etc/apt/sources.list; \
    fi \
 && apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get upgrade -y -qq && rm -rf /var/lib/apt/lists/*

FROM debian AS build
ARG JOBS=2
ENV DEBIAN_FRONTEND=noninteractive
# The package list first and alone, so that a source change does not invalidate the layer that installs them.
COPY scripts/install-deps.sh /src/scripts/install-deps.sh
RUN bash /src/scripts/install-deps.sh --image-build && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
# Same flags as a developer's build (docs/architecture.md), without tests and benchmarks. CCACHE_BASEDIR and LANG
# (ccache hashes the locale) make the entries those of a host's build in any folder, so a host cache mounted at
# /ccache also serves this build where the host has the image's package versions.
ENV CCACHE_DIR=/ccache CCACHE_BASEDIR=/src LANG=C.UTF-8
RUN rm -rf build-image \
 && cmake -S . -B build-image -G Ninja -DCMAKE_BUILD_TYPE=Release -DPMA_WERROR=ON -DPMA_BUILD_TESTS=OFF \
      -DPMA_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
 && cmake --build build-image -j"${JOBS}" --target pma \
 && (cd build-image && cpack -G DEB) \
 && mkdir -p /deb && cp build-image/pma_*.deb /deb/

# The runtime: the pma package (apt resolves its Fast DDS, yaml-cpp, SQLite, gnuplot, ... dependencies), the
# `fastdds discovery` server and chart.js for the monitor's web view; no compiler, no -dev package.
FROM debian AS runtime-base
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends fastdds-tools libjs-chart.js \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --create-home --home-dir /data pma \
 && mkdir -p /data/out /data/campaign && chown -R pma:pma /data

FROM runtime-base AS runtime
COPY --from=build /deb/ /tmp/deb/
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends /tmp/deb/pma_*.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/deb
USER pma
WORKDIR /data
# Containers have a /dev/shm each: Fast DDS's default transports would carry nothing between them (docs/dds.md,
# "Transports"), so every participant talks UDP; ROS_DISCOVERY_SERVER, set by the compose file, adds the server.
ENV FASTRTPS_DEFAULT_PROFILES_FILE=/usr/share/pma/profiles/udp_only.xml
ENTRYPOINT ["pma"]
CMD ["--help"]
