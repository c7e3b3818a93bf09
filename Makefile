# make demo: run the main demo (the tapered proboscis roll); make test: run the test suite. Both set up first.
SHELL := /bin/bash
PY := /usr/bin/python3
VENV := .venv
DEBIAN_PACKAGES := python3-dolfinx python3-gmsh python3-meshio python3-pytest python3-venv python3-matplotlib \
	python3-scipy python3-mpi4py python3-petsc4py python3-setuptools python3-wheel \
	libopenblas0-serial openmpi-bin
# Pictures: Debian 13 packages pyvista; on Debian 12 pyvista comes from PyPI *without* its dependencies
# (which would pull numpy 2 and PyPI's VTK over Debian's), on Debian's VTK 9.1, Pillow and pooch.
RELEASE := $(shell . /etc/os-release 2>/dev/null && echo $$VERSION_ID)
ifeq ($(RELEASE),12)
PICTURE_PACKAGES := python3-vtk9 python3-pil python3-pooch xvfb xauth
PIP_NO_DEPS := pyvista==0.43.10 scooby==0.12.1
else
PICTURE_PACKAGES := python3-pyvista python3-pil xvfb xauth
PIP_NO_DEPS :=
endif
STAMP := $(VENV)/.lcfilm-installed

.PHONY: setup demo test validate benchmark lint clean
setup: $(STAMP)

$(STAMP): pyproject.toml tools/install-debian.sh Makefile
	bash tools/install-debian.sh $(DEBIAN_PACKAGES) $(PICTURE_PACKAGES)
	test -x $(VENV)/bin/python || $(PY) -m venv --system-site-packages $(VENV)
	$(if $(PIP_NO_DEPS),$(VENV)/bin/python -m pip install --quiet --no-deps $(PIP_NO_DEPS))
	$(VENV)/bin/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

demo: setup
	cd demos && ../$(VENV)/bin/python proboscis_roll.py

test: setup
	$(VENV)/bin/python -m pytest -q -ra tests

validate: setup
	$(VENV)/bin/lcfilm validate --fidelity accurate

benchmark: setup
	$(VENV)/bin/python benchmarks/fidelity.py

lint: setup
	$(VENV)/bin/python -m pip install --quiet ruff && $(VENV)/bin/ruff check lcfilm tests demos benchmarks

clean:
	rm -rf $(VENV) build *.egg-info
