# demix: the two commands a user needs are `make demo` and `make test`.
BUILD ?= build
JOBS ?= 2
PY := /usr/bin/python3
DEMO_OUT ?= out/demo

.PHONY: deps configure program build test validate validate-long demo bench clean test-slurm

deps:
	@bash scripts/install_deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null

# The program alone (build/demix): what the demo needs.
program: configure
	@cmake --build $(BUILD) -j $(JOBS) --target demix

# Everything: the program, the test suite and the kernel benchmark.
build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# Unit and verification tests (the fast default suite).
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE "validation|long"

# Longer validation runs (CTest label `validation`).
validate: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -L validation

# Validations too long for CI (CTest label `long`): the superquadric heaps of
# the angle-of-repose check (two seeds of each, about 17 minutes on 2 cores).
validate-long: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -L long

# `demix campaign run --slurm` against a real one-node Slurm cluster started
# here (as root; installs Slurm and munge from Debian first; about a minute).
test-slurm: build
	@bash scripts/install_slurm.sh
	@$(PY) tests/slurm_test.py $(BUILD)/demix $(BUILD)/slurm_test_out

# A real example: Brazil-nut segregation in a vibrated cylinder (about two
# minutes); builds only the program. A second `make demo` replaces the first.
# One thread: on a machine busy with other work, two threads that wait
# for each other at every step's barriers ran a drum case 8 times slower than
# one (with OpenMP then; OMP_WAIT_POLICY=passive made it 2 times slower); same
# results either way.
demo: program
	@$(BUILD)/demix run examples/study004_vibrated_bed/quick.toml --out $(DEMO_OUT) --overwrite
	@$(PY) scripts/plot_heights.py $(DEMO_OUT)/timeseries.csv $(DEMO_OUT)/heights.png
	@$(BUILD)/demix plot $(DEMO_OUT)
	@echo ""
	@echo "demo results in $(DEMO_OUT)/:"
	@echo "  particles.pvd, walls.pvd   open in ParaView (frames in $(DEMO_OUT)/frames/)"
	@echo "  contacts.pvd               contacts as lines coloured by normal force (force chains)"
	@echo "  timeseries.csv             kinetic energy, contacts, mean heights per species, wall forces"
	@echo "  summary.json               stages, steps, speeds"
	@echo "  heights.png                mean height of large and small spheres over time"
	@echo "  probes/segregation.png     D_sv and D_sr over the vibration with the fitted kinetics"
	@echo "                             (values in probes/segregation.json)"
	@echo "  probes/*.png               Lacey/Danckwerts/RSD by bin size, coordination and contacts by type,"
	@echo "                             rose diagrams, height and radius densities, number maps"

# The dense-bed benchmark of ../shared/bench (demix only).
bench: program
	@$(BUILD)/demix run bench/dense_bed.toml --out out/bench --overwrite

clean:
	rm -rf $(BUILD) out

# Study 003's shape effect: the mixed quick case with sinter as clumps and as
# spheres, five fillings each (about 40 minutes on 2 cores); rewrites
# examples/study003_hopper_chute_heap/shape_effect.{csv,json}, which the
# study's validation check reads.
# Study 002's shape segregation: spheres with superquadrics of n = 4.55 and
# 10.05 (9 revolutions each) and n = 2.5 (3 revolutions) in the quick drum,
# two at a time (about 12 minutes on 2 cores); rewrites
# examples/study002_drum/shape_segregation.{csv,json} and shape_annuli.png,
# which tests/validation/study002_shape_check.py reads.
.PHONY: study002-shape
study002-shape: program
	@$(PY) examples/study002_drum/shape_runs.py $(BUILD)/demix out/study002_shape --jobs $(JOBS)

.PHONY: study003-shape
study003-shape: program
	@$(PY) examples/study003_hopper_chute_heap/shape_effect.py $(BUILD)/demix out/shape_effect --jobs $(JOBS)
