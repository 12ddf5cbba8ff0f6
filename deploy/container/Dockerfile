# syntax=docker/dockerfile:1
# slabfarm's image (docs/deploy.md "The image"): one image for the master and the workers.
# Build from the repository's top folder:
#   docker build -f deploy/container/Dockerfile \
#     --build-arg SLABFARM_GIT_COMMIT=$(git describe --always --dirty) -t slabfarm:0.1.0 .
# Stage `build` installs the build's Debian packages (scripts/setup --package), builds and
# makes the .deb (cpack -G DEB); stage `runtime` installs that .deb with apt, so its Depends
# (from dpkg-shlibdeps) bring exactly the shared libraries it needs, and nothing else.

FROM debian:bookworm AS build
# .git is not in the context (Dockerfile.dockerignore): the commit --version reports comes in here.
ARG SLABFARM_GIT_COMMIT=unknown
WORKDIR /src
COPY . /src
RUN apt-get update -qq \
 && scripts/setup --package \
 && cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
          -DSLABFARM_GIT_COMMIT=${SLABFARM_GIT_COMMIT} \
 && cmake --build build \
 && cd build && cpack -G DEB \
 && mv slabfarm_*.deb /slabfarm.deb

FROM debian:bookworm-slim AS runtime
# A fixed uid/gid (7450, the farm's port) so volumes and Kubernetes' securityContext can name
# it; the package's postinst finds the user made and leaves it.
RUN groupadd --system --gid 7450 slabfarm \
 && useradd --system --uid 7450 --gid 7450 --no-create-home --home-dir /var/lib/slabfarm \
            --shell /usr/sbin/nologin slabfarm
COPY --from=build /slabfarm.deb /tmp/slabfarm.deb
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends /tmp/slabfarm.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/slabfarm.deb \
 && install -d -o slabfarm -g slabfarm /var/lib/slabfarm/spool /var/cache/slabfarm
COPY deploy/container/entrypoint.sh /usr/local/bin/slabfarm-entrypoint
USER slabfarm
# The master's spool (scene bundles, journal, default outputs); the workers' bundle cache.
VOLUME ["/var/lib/slabfarm", "/var/cache/slabfarm"]
# The farm (ZeroMQ) and the master's HTTP (monitor, /metrics).
EXPOSE 7450 9450
ENTRYPOINT ["/usr/local/bin/slabfarm-entrypoint"]
CMD ["master"]
