# Quick start: `make run` (the main job) and `make test` (the whole test suite).
# Both install the system packages they need first (Debian/Ubuntu; root or sudo).
CARGO ?= cargo
OUT ?= out
# Build: libudev for gilrs (joystick). Tests and rendering: the Vulkan software driver
# (lavapipe) and a virtual X display for the window smoke test, plus the X libraries winit loads.
SYSTEM_PACKAGES := pkg-config libudev-dev mesa-vulkan-drivers libvulkan1 xvfb xauth \
  libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon0 libxkbcommon-x11-0

.PHONY: run test lint bench figures deps check-cargo

check-cargo:
	@command -v $(CARGO) >/dev/null 2>&1 || { \
	  echo "cargo not found: install Rust (https://rustup.rs or 'apt-get install cargo')"; exit 1; }

## Install the missing system packages (nothing happens when all are present).
deps:
	@missing=""; for p in $(SYSTEM_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; \
	fi

## Fly the throttle-step scenario through every algorithm; CSV + run.json + frames in $(OUT)/.
run: deps check-cargo
	$(CARGO) run --release -- run throttle-step --cueing all --out $(OUT) --render

## Unit and integration tests (release build: the tests fly whole scenarios at 1 kHz), then
## the headless core alone (no window, renderer or joystick: no system libraries needed).
test: deps check-cargo
	$(CARGO) test --release
	$(CARGO) build --release --no-default-features
	$(CARGO) test --release --no-default-features

## Formatting, lints and doc links, as CI runs them.
lint: deps check-cargo
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets --release -- -D warnings
	$(CARGO) clippy --all-targets --release --no-default-features -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --release --no-deps

## Throughput of every stage and of the pipeline, then the criterion benches.
bench: deps check-cargo
	$(CARGO) run --release -- bench --render
	$(CARGO) bench

## The seeds' figures, reproduced: docs/seed-figures.md and docs/seed-figures/*.png.
figures: check-cargo
	$(CARGO) run --release --no-default-features -- figures --out docs
