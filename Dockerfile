# lcfilm on Debian 13 (dolfinx 0.9.0, PETSc 3.22, pyvista 0.44), installed by tools/install.sh: the same
# script `tools/debian13-chroot.sh` runs in the Debian 13 root that CI tests on every change.
#
#   docker build -t lcfilm .
#   docker run --rm -v "$PWD/results:/work" lcfilm                  # main demo → results/output/
#   docker run --rm -v "$PWD/results:/work" lcfilm mpirun -n 4 lcfilm run /opt/lcfilm/demos/proboscis_roll.toml --out /work/proboscis
FROM debian:trixie-20251208
ENV DEBIAN_FRONTEND=noninteractive PYVISTA_OFF_SCREEN=true \
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
    OMPI_MCA_rmaps_base_oversubscribe=1
WORKDIR /opt/lcfilm
COPY . .
RUN bash tools/install.sh && rm -rf /var/lib/apt/lists/*
ENV PATH=/opt/lcfilm/.venv/bin:$PATH
WORKDIR /work
CMD ["python", "/opt/lcfilm/demos/proboscis_roll.py"]
