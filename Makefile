# make demo: run the main demo; make test: run the test suite. Both set up first.
SHELL := /bin/bash
PY := /usr/bin/python3
VENV := .venv
DEBIAN_PACKAGES := python3-dolfinx python3-gmsh python3-meshio python3-pytest python3-venv python3-matplotlib \
	python3-scipy python3-mpi4py python3-petsc4py python3-setuptools python3-wheel \
	libopenblas0-serial openmpi-bin
STAMP := $(VENV)/.lcfilm-installed

.PHONY: setup demo test validate benchmark lint clean
setup: $(STAMP)

$(STAMP): pyproject.toml tools/install-debian.sh
	bash tools/install-debian.sh $(DEBIAN_PACKAGES)
	test -x $(VENV)/bin/python || $(PY) -m venv --system-site-packages $(VENV)
	$(VENV)/bin/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

demo: setup
	cd demos && ../$(VENV)/bin/python timoshenko_bilayer.py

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
