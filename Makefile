# shadelab: `make demo` renders the demo scene, `make test` runs the whole suite. Both install
# the Debian packages they need when absent (apt-get, as root).
DEBS := mesa-vulkan-drivers libvulkan1 libvulkan-dev vulkan-validationlayers \
        libshaderc-dev glslang-dev spirv-tools pkg-config
CARGO ?= cargo
# Mesa 25's lavapipe, project-local (target/mesa25, from bookworm-backports) when the system's
# Mesa is older; the system's Mesa is not touched. `make SHADELAB_SYSTEM_MESA=1 test` uses the
# system's Mesa. MESA_ENV expands, when the recipe runs, to VK_DRIVER_FILES=<local ICD> (or to
# nothing: system Mesa); see tools/mesa-local.sh.
MESA_DIR := $(CURDIR)/target/mesa25
MESA_ENV = $$(sh tools/mesa-local.sh env $(MESA_DIR))
export SHADELAB_SYSTEM_MESA
# The validation layer on for the tests (the suite fails on any message).
TEST_ENV := SHADELAB_VALIDATION=1 MESA_SHADER_CACHE_DISABLE=true \
            SHADELAB_CACHE_DIR=$(CURDIR)/target/spirv-cache-test

.PHONY: all deps mesa build demo test bench accuracy explorer views sampling energy-sheet fuzz clippy fmt clean

all: build

deps:
	@missing=""; for p in $(DEBS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  if [ "$$(id -u)" -ne 0 ]; then echo "run as root (or: sudo apt-get install$$missing)"; exit 1; fi; \
	  DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	fi
	@command -v $(CARGO) >/dev/null || { echo "cargo not found: install Rust (https://rustup.rs)"; exit 1; }

# Idempotent: quick no-op once target/mesa25/lvp_icd.json exists; never fails the build.
mesa: deps
	@sh tools/mesa-local.sh setup $(MESA_DIR)

build: deps
	$(CARGO) build --release

demo: build mesa
	env $(MESA_ENV) ./target/release/shadelab render assets/scenes/demo.toml -o demo.png --exr demo.exr --timings
	@echo "wrote demo.png and demo.exr"

# The report-page test renders in Debian's headless Chromium; the .brdf translation's tests
# compile its output with glslang's own command-line compiler and SPIRV-Tools (spirv-tools);
# tests/field_tools.rs checks compare against OpenImageIO's idiff (openimageio-tools) and
# NVIDIA's FLIP (flip-evaluator from PyPI, in a venv the test makes under target/).
test: DEBS += chromium glslang-tools openimageio-tools
test: deps mesa
	env $(MESA_ENV) $(TEST_ENV) $(CARGO) test --release

# Run time against error on the seed and asset scenes (not part of `make test`): every size and
# precision on the project's lavapipe (Mesa 25), the skip switches at 1080p f32, the 1080p f32
# table again on the system's Mesa (docs/bench/mesa22), then the criterion benches.
BENCH_SCENES = $(wildcard ../shared/seed-framework/scenes/*.toml) assets/scenes/*.toml
bench: build mesa
	env $(MESA_ENV) ./target/release/shadelab bench $(BENCH_SCENES) \
	  --sizes 500x480,1920x1080,3840x2160 --runs 7 --fit --energy --report docs/bench
	env $(MESA_ENV) ./target/release/shadelab bench $(BENCH_SCENES) --switches \
	  --sizes 1920x1080 --precision f32 --runs 5 --report docs/bench
	SHADELAB_SYSTEM_MESA=1 ./target/release/shadelab bench $(BENCH_SCENES) \
	  --sizes 1920x1080 --precision f32 --runs 7 --report docs/bench/mesa22
	env $(MESA_ENV) $(CARGO) bench --bench raster --bench cpu_reference

# The stress suite over 10^6 random direction pairs per case: regenerates docs/accuracy/ (an
# output set of its own: accuracy.md, its plots and page).
accuracy: build mesa
	env $(MESA_ENV) ./target/release/shadelab stress --samples 1000000 --report docs/accuracy

# The lab on BRDF Explorer's 40 files (../shared/brdf-explorer): regenerates docs/explorer/.
explorer: build mesa
	env $(MESA_ENV) ./target/release/shadelab stress ../shared/brdf-explorer/*.brdf --samples 1000000 --report docs/explorer

# The explorer's views of the seed Cook-Torrance against GGX, Oren-Nayar's two phi readings and
# Disney (built in and BRDF Explorer's file), and the roughness sweep of the seed Cook-Torrance
# scene against one `render` process per value: regenerates docs/explore/views and docs/sweep.
SEED_CT = ../shared/seed-framework/scenes/cook-torrance-lambert.toml
views: build mesa
	rm -rf docs/explore/views docs/sweep
	env $(MESA_ENV) ./target/release/shadelab explore assets/brdfs/seed-cook-torrance.toml assets/brdfs/ggx.toml -o docs/explore/views/cook-torrance-ggx
	env $(MESA_ENV) ./target/release/shadelab explore assets/brdfs/oren-nayar.toml --set phi=polar,azimuth -o docs/explore/views/oren-nayar
	env $(MESA_ENV) ./target/release/shadelab explore assets/brdfs/disney.toml ../shared/brdf-explorer/disney.brdf -o docs/explore/views/disney
	env $(MESA_ENV) ./target/release/shadelab sweep $(SEED_CT) --set materials.teapot.brdfs.1.roughness=0.05..0.75:8 \
	  -o docs/sweep/seed-cook-torrance --vs-processes

# The energy sweep sheets (docs/energy/spheres.png, spheres-cook-torrance.png,
# spheres-disney.png): lit spheres of each compensated unit's white lobe, roughness 0.1..1
# across, single scattering and multiscatter = true down, by `shadelab sweep` on
# assets/scenes/energy/MODEL.toml (its white-furnace keys).
ENERGY_BRDF = materials.sphere.brdfs.0
energy-sheet: build mesa
	rm -rf target/energy-sheet
	env $(MESA_ENV) ./target/release/shadelab sweep assets/scenes/energy/ggx.toml --set $(ENERGY_BRDF).alpha=0.1..1:10 \
	  --set $(ENERGY_BRDF).multiscatter=false,true -o target/energy-sheet/ggx
	for m in cook-torrance disney; do env $(MESA_ENV) ./target/release/shadelab sweep assets/scenes/energy/$$m.toml \
	  --set $(ENERGY_BRDF).roughness=0.1..1:10 --set $(ENERGY_BRDF).multiscatter=false,true -o target/energy-sheet/$$m || exit 1; done
	mkdir -p docs/energy
	cp target/energy-sheet/ggx/sheet.png docs/energy/spheres.png
	for m in cook-torrance disney; do cp target/energy-sheet/$$m/sheet.png docs/energy/spheres-$$m.png; done

# The samplers' full report (docs/sampling/): every built-in BRDF at 1e7 draws per view and
# four roughnesses on the device, BRDF Explorer's 40 files with their generic samplers, one
# histogram figure, and bench --sampling's rates and power. Exit 2 (a failed test) does not
# stop it: the report says which (orennayar.brdf at V = N is NaN by its formula).
SAMPLING = env $(MESA_ENV) ./target/release/shadelab sampling --samples 1e7 --plots failed
ROUGH = 0.001,0.1,0.5,1
sampling: build mesa
	rm -rf docs/sampling
	$(SAMPLING) lambert-brdf -o docs/sampling/lambert-brdf || [ $$? -eq 2 ]
	$(SAMPLING) oren-nayar --set phi=polar,azimuth -o docs/sampling/oren-nayar || [ $$? -eq 2 ]
	$(SAMPLING) cook-torrance --set roughness=$(ROUGH) -o docs/sampling/cook-torrance || [ $$? -eq 2 ]
	$(SAMPLING) ggx --set alpha=$(ROUGH) -o docs/sampling/ggx || [ $$? -eq 2 ]
	$(SAMPLING) disney --set roughness=$(ROUGH) -o docs/sampling/disney || [ $$? -eq 2 ]
	env $(MESA_ENV) ./target/release/shadelab sampling ../shared/brdf-explorer/*.brdf --samples 1e6 --wo 0,45,80 \
	  --plots failed -o docs/sampling/brdf-explorer || [ $$? -eq 2 ]
	env $(MESA_ENV) ./target/release/shadelab sampling ggx --set alpha=0.5 --wo 60 --samples 1e8 -o docs/sampling/figure
	env $(MESA_ENV) ./target/release/shadelab bench --sampling --runs 5 --report docs/sampling/bench

# Fuzz the file readers (scene, BRDF, OBJ, SPIR-V cache entries) for FUZZ_SECONDS each; needs
# the nightly toolchain and installs cargo-fuzz when absent. Not part of `make test`, which
# replays the committed corpus and crash reproducers (tests/fuzz_corpus.rs).
# The confinement target (mutated .brdf shader bodies, each accepted one compiled and its
# SPIR-V checked twice) also starts from BRDF Explorer's 40 files, read where they lie; it runs
# without LeakSanitizer, since glslang (C++, inside libshaderc) leaks about 500 bytes on every
# shader that fails to compile: -detect_leaks=0 for libFuzzer's checks during the run, and
# ASAN_OPTIONS=detect_leaks=0 for the report at exit, which would otherwise fail the target.
FUZZ_TARGETS := scene brdf obj spirv_cache explorer_file confine
FUZZ_SECONDS ?= 30
fuzz:
	@command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --locked
	cd fuzz && for t in $(FUZZ_TARGETS); do \
	  seeds=""; leaks=""; asan=""; \
	  if [ $$t = confine ]; then seeds=$(CURDIR)/../shared/brdf-explorer; leaks=-detect_leaks=0; asan=detect_leaks=0; fi; \
	  ASAN_OPTIONS=$$asan cargo +nightly fuzz run -O $$t corpus/$$t $$seeds -- -max_total_time=$(FUZZ_SECONDS) -max_len=4096 $$leaks || exit 1; \
	done

clippy:
	$(CARGO) clippy --release --all-targets -- -D warnings

# The one formatting style (rustfmt.toml); needs rustfmt (rustup component add rustfmt).
fmt:
	$(CARGO) fmt --check

clean:
	$(CARGO) clean
