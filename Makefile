# Quick start: `make run` (the main job) and `make test` (the whole test suite).
# Both need only a Rust toolchain (cargo); no system packages are required yet.
CARGO ?= cargo
OUT ?= out

.PHONY: run test lint bench check-cargo

check-cargo:
	@command -v $(CARGO) >/dev/null 2>&1 || { \
	  echo "cargo not found: install Rust (https://rustup.rs or 'apt-get install cargo')"; exit 1; }

## Fly the throttle-step scenario through every algorithm; CSV + run.json in $(OUT)/.
run: check-cargo
	$(CARGO) run --release -- run throttle-step --cueing all --out $(OUT)

## Unit and integration tests (release build: the tests fly whole scenarios at 1 kHz).
test: check-cargo
	$(CARGO) test --release

## Formatting and lints, as CI runs them.
lint: check-cargo
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets --release -- -D warnings

## Throughput of every stage and of the pipeline, then the criterion benches.
bench: check-cargo
	$(CARGO) run --release -- bench
	$(CARGO) bench
