# The two commands the README promises. Both install what is missing first (scripts/setup.sh).
#   make run    open the viewer (headless: render the default scene to a PNG, print GPU times)
#   make test   every test: CPU tests, and GPU tests on lavapipe with validation on
# One cargo profile (release) for runs, tests and benches, so shaderc is built once.

CARGO ?= cargo
# Golden images are compared with lavapipe at a pinned vector width.
export LP_NATIVE_VECTOR_WIDTH ?= 256

.PHONY: run test setup fmt bench

setup:
	@bash scripts/setup.sh

run: setup
	$(CARGO) run --release --quiet -- $(ARGS)

test: setup
	$(CARGO) test --release --no-fail-fast

fmt:
	$(CARGO) fmt --all

bench: setup
	$(CARGO) bench
