# lcfilm on Debian 13 (dolfinx 0.9.0, PETSc 3.22), installed with the same script as `make setup`.
FROM debian:trixie-20251208
ENV DEBIAN_FRONTEND=noninteractive PYVISTA_OFF_SCREEN=true \
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
RUN apt-get update -q && apt-get install -y -q --no-install-recommends make ca-certificates && \
    rm -rf /var/lib/apt/lists/*
WORKDIR /opt/lcfilm
COPY . .
RUN make setup && rm -rf /var/lib/apt/lists/*
ENV PATH=/opt/lcfilm/.venv/bin:$PATH
WORKDIR /work
CMD ["make", "-C", "/opt/lcfilm", "demo"]
