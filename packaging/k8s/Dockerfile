# GraspForge's headless exporter as a container image for packaging/k8s/ (docs/CLUSTER.md).
# Build from the repository root and push where the cluster pulls from:
#
#   docker build -f packaging/k8s/Dockerfile -t registry.example.org/graspforge:latest .
#   docker push registry.example.org/graspforge:latest
#
# then set `image:` in shards-job.yaml and merge-job.yaml. The first stage builds the headless
# preset (no GUI) with the Debian packages of packaging/setup.sh; the second holds only the
# binary and the Debian packages of the libraries it loads.

FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY . /src
RUN packaging/setup.sh --no-build \
 && cmake --preset headless \
 && cmake --build build-headless --target graspforge -j"$(nproc)" \
 && cmake --install build-headless --prefix /opt/graspforge \
 && packaging/k8s/runtime-packages.sh /opt/graspforge/bin/graspforge \
    > /opt/graspforge/runtime-packages.txt

FROM debian:12-slim
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /opt/graspforge /opt/graspforge
RUN apt-get update \
 && xargs -a /opt/graspforge/runtime-packages.txt \
      apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* \
 && ln -s /opt/graspforge/bin/graspforge /usr/local/bin/graspforge \
 && graspforge --version
CMD ["graspforge", "--help"]
