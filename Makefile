# Two commands do everything on a fresh machine:  make reproduce  and  make test.
PROFILE ?= standard
SEED ?= 0
EXECUTOR ?= local
WORKERS ?= 0
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl

.PHONY: venv reproduce test unit lint models lab strip clean

$(STAMP): environment.txt environment-ray.txt pyproject.toml scripts/setup_system.sh scripts/torch_source.py .pre-commit-config.yaml
	@py=$$(bash scripts/setup_system.sh | tail -n 1) && \
	  { test -x $(PY) || $$py -m venv $(VENV); }
	@# torch's CPU build: PyTorch's CPU wheel index is added only where pip's sources lack it
	$(PY) -m pip install --quiet -r environment.txt -r environment-ray.txt $$($(PY) scripts/torch_source.py)
	$(PY) -m pip install --quiet --no-deps -e .
	$(PY) -m ipykernel install --sys-prefix --name octolib --display-name "octolib (.venv)" >/dev/null
	@# notebooks are committed without outputs: .gitattributes sends *.ipynb through nbstripout
	@if git rev-parse --git-dir >/dev/null 2>&1; then \
	  git config filter.nbstripout.clean "'$(CURDIR)/$(PY)' -m nbstripout --keep-id" && \
	  git config filter.nbstripout.smudge cat && \
	  git config filter.nbstripout.required true && \
	  git config diff.ipynb.textconv "'$(CURDIR)/$(PY)' -m nbstripout --keep-id -t" && \
	  echo "setup: git strips notebook outputs on commit (nbstripout filter)"; fi
	@# ruff (check and format) and nbstripout before every commit, with the venv's own tools
	@if git rev-parse --git-dir >/dev/null 2>&1; then \
	  $(VENV)/bin/pre-commit install >/dev/null && \
	  echo "setup: pre-commit runs ruff and nbstripout on every commit"; fi
	@$(PY) -c "import sys, torch, mujoco, ray; assert torch.version.cuda is None and ('+cpu' in torch.__version__ or sys.platform != 'linux'), 'not the CPU build: torch ' + torch.__version__; print('setup: torch', torch.__version__, '| mujoco', mujoco.__version__, '| ray', ray.__version__)"
	@touch $@

venv: $(STAMP)

# only the standard run publishes (figures/, REPORT.md, the README's findings); others write build/<profile>/
reproduce: venv  ## run the whole workbook (PROFILE=quick|standard|paper EXECUTOR=local|ray WORKERS=N)
	$(VENV)/bin/octolib run --profile $(PROFILE) --seed $(SEED) --executor $(EXECUTOR) --workers $(WORKERS) $(if $(filter standard,$(PROFILE)),--publish)

# two pytest-xdist workers; tests/conftest.py keeps the quick workbook's tests (and the
# browser and Ray tests) on one worker each, so the notebooks run once, beside the unit tests
test: venv  ## unit tests plus every notebook at profile quick, on 2 cores; prints its time
	@start=$$(date +%s); $(PY) -m pytest -q -n 2 --dist loadgroup --durations=8; rc=$$?; \
	  echo "make test: $$(( $$(date +%s) - start )) s wall (exit $$rc)"; exit $$rc

unit: venv  ## fast unit tests (no slow ones, no notebooks, no browser, no Ray; < 3 min on 2 cores)
	$(PY) -m pytest -q -m "not slow and not workbook and not browser and not ray"

lint: venv  ## ruff check, then mypy on octolib/core (what CI runs first)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy

models: venv  ## each twin as MJCF for MuJoCo's viewer: build/models/<robot>_<variant>.xml
	$(PY) scripts/write_models.py build/models

lab: venv  ## JupyterLab on loopback with the project's kernel
	$(VENV)/bin/jupyter lab --ip 127.0.0.1 --no-browser --notebook-dir notebooks $(if $(filter 0,$(shell id -u)),--allow-root)

strip: venv  ## remove outputs from the committed notebooks
	$(VENV)/bin/octolib strip

clean:
	rm -rf build .pytest_cache  # build/ holds setuptools' leftovers too (build/setuptools)
