# One command each on a fresh machine: the venv is made and the project installed
# into it the first time (and again when pyproject.toml changes).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= outputs

.PHONY: demo test bench clean campaigns sweep

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# The main job: the rendered arm servoing its wrist camera (dynamic plant, headless);
# it prints where its outputs are (trace, summary, plots, meshcat.html).
demo: $(STAMP)
	$(VENV)/bin/drake-vs run diagrams/arm_ibvs.yaml --out $(OUT)/demo

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) benchmarks/bench_free_camera.py
	$(PY) benchmarks/bench_arm.py
	$(PY) benchmarks/bench_numerical_interaction.py
	$(PY) benchmarks/bench_lqg.py
	$(PY) benchmarks/bench_interaction_modes.py
	$(PY) benchmarks/bench_tracking.py
	$(PY) benchmarks/bench_pan_tilt.py
	$(PY) benchmarks/bench_joint_laws.py
	$(PY) benchmarks/bench_quadrotor.py
	$(PY) benchmarks/bench_batch.py
	$(PY) benchmarks/bench_fiducials.py
	$(PY) benchmarks/bench_arm_renderers.py  # VTK vs GL: needs an X display (xvfb-run -a make bench)

# Every shipped campaign (campaigns/*.yaml) into $(OUT)/campaigns/<name>/; rerun to
# resume. One: make sweep CAMPAIGN=campaigns/free_camera_points.yaml
campaigns: $(STAMP)
	for c in campaigns/*.yaml; do \
	  $(VENV)/bin/drake-vs sweep $$c --out $(OUT)/campaigns/$$(basename $$c .yaml) || exit $$?; \
	done

sweep: $(STAMP)
	$(VENV)/bin/drake-vs sweep $(CAMPAIGN) --out $(OUT)/campaigns/$(basename $(notdir $(CAMPAIGN)))

clean:
	rm -rf $(OUT) .pytest_cache
