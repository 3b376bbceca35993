# animcli: everything sets itself up from a bare Python with pip.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint bench fuzz clean

DEMO_STAMP := $(VENV)/.demo-installed

# the demo needs animcli alone; the tests add their oracles, the linters and the video extra
$(DEMO_STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e .
	touch $(DEMO_STAMP)

$(STAMP): pyproject.toml $(DEMO_STAMP)
	$(BIN)/pip install --quiet -e '.[test,dev,video]'
	touch $(STAMP)

demo: $(DEMO_STAMP)
	@mkdir -p out
	$(BIN)/animcli check examples/arm.yaml
	$(BIN)/animcli interpolate examples/arm.yaml -o out/arm.csv
	$(BIN)/animcli plot examples/arm.yaml -o out/arm.png
	$(BIN)/animcli plot examples/arm.yaml -o out/head-modes.png --channels head --compare slerp,nlerp,squad,spline --velocity --sphere
	$(BIN)/animcli render examples/arm.yaml -o out/arm.gif
	$(BIN)/animcli render examples/robot.yaml -o out/robot.gif
	$(BIN)/animcli render examples/tumble.yaml -o out/tumble.gif
	$(BIN)/animcli plot examples/cart.yaml -o out/cart.png
	$(BIN)/animcli render examples/cart.yaml -o out/cart.gif
	$(BIN)/animcli render examples/flythrough.yaml -o out/flythrough.gif
	@echo "demo: samples in out/arm.csv ($$(wc -l < out/arm.csv) lines); plots out/arm.png, out/head-modes.png,"
	@echo "      out/cart.png; animations out/arm.gif, out/robot.gif, out/tumble.gif, out/cart.gif, out/flythrough.gif"

# test-only oracles from npm (Khronos glTF-Validator, three.js), pinned by package-lock.json; where npm
# is absent the tests that need them skip with a one-line reason
NODE_STAMP := node_modules/.installed
$(NODE_STAMP): package.json package-lock.json
	@if command -v npm >/dev/null 2>&1; then npm ci --ignore-scripts --no-audit --no-fund --loglevel=error && touch $(NODE_STAMP); \
	else echo "npm not found: the glTF-Validator and three.js tests will skip"; fi

test: $(STAMP) $(NODE_STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check animcli tests benchmarks
	$(BIN)/ruff format --check animcli tests benchmarks
	$(BIN)/mypy animcli

bench: $(STAMP)
	$(BIN)/python -m benchmarks

fuzz: $(STAMP)
	ANIMCLI_FUZZ_EXAMPLES=3000 $(BIN)/python -m pytest tests/test_fuzz.py tests/test_loader.py tests/test_hostile_gltf.py -k "fail_cleanly or only_clip_error or fuzzing"

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache node_modules
