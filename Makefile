# valvetrain_hil: the two commands are `make demo` and `make test` (README.md).
# Debian's ROS lives under /usr; a pyenv python3 first on PATH breaks catkin, so /usr/bin
# goes first for everything here.
SHELL := /bin/bash
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
BUILD ?= build
JOBS ?= 2
VALVETRAIN := $(BUILD)/devel/bin/valvetrain
SETUP := source $(BUILD)/devel/setup.bash

.PHONY: all deps build demo test test-asan fuzz-build fuzz tsan-build soak sensor-plots bench can-code reproduce study fidelity clean

all: build

deps:
	@scripts/install_deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON \
	  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DVT_PYTHON=$(CURDIR)/.venv/bin/python $(CMAKE_EXTRA) > $(BUILD).configure.log 2>&1 \
	  || { cat $(BUILD).configure.log; exit 1; }
	@cmake --build $(BUILD) -j$(JOBS) -- --no-print-directory

demo: build
	@mkdir -p out
	@$(SETUP) && $(VALVETRAIN) simulate config/engine_4cyl_diesel.yaml --cam-rpm 1100 \
	  --duration 0.0546 --out out/demo.bag --out out/demo.csv
	@/usr/bin/python3 scripts/plot_run.py out/demo.csv out/demo.png
	@echo "comparison of the shipped SYNTHETIC bench bag (test/data/demo_bench.bag) with the model:"
	@$(SETUP) && $(VALVETRAIN) compare --measured test/data/demo_bench.bag --model config/engine_4cyl_diesel.yaml \
	  --topic /bench/valve_accel/in_2 --reference /bench/cam_state --report out/compare --quiet

# Every result file that must appear: one per gtest source, the Python suite, the layer rule.
EXPECTED_RESULTS = $(patsubst test/%.cpp,gtest-%.xml,$(wildcard test/test_*.cpp)) \
  pytest-python.xml layers-header_rules.xml \
  rostest-test_rostest_simulator_node.xml rosunit-simulator_node_topics.xml \
  rostest-test_rostest_simulator_fast.xml rosunit-simulator_fast_topics.xml \
  rostest-test_rostest_bench_missing_interface.xml rosunit-bench_missing_interface.xml \
  rostest-test_rostest_compare.xml rosunit-comparison_report.xml \
  rostest-test_rostest_scenario.xml rosunit-simulator_scenario.xml

# The libFuzzer targets (test/fuzz), with clang, ASan and UBSan, in their own tree.
FUZZ_BUILD = build-fuzz
fuzz-build: build
	@if [ -n "$(SKIP_SANITIZER_TREES)" ]; then exit 0; fi; \
	cmake -S test/fuzz -B $(FUZZ_BUILD) -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
	  -DVT_MESSAGE_INCLUDE=$(CURDIR)/$(BUILD)/devel/include -DPYTHON_EXECUTABLE=/usr/bin/python3 \
	  > $(FUZZ_BUILD).configure.log 2>&1 || { cat $(FUZZ_BUILD).configure.log; exit 1; }; \
	cmake --build $(FUZZ_BUILD) -j$(JOBS) -- --no-print-directory

# Open-ended fuzzing from the committed corpora: FUZZ_SECONDS per target (default 600); new
# units land in build-fuzz/corpus/<target>, findings in build-fuzz/findings.
FUZZ_SECONDS ?= 600
fuzz: fuzz-build
	@for t in engine_config bag_reader can_receive; do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$t $(FUZZ_BUILD)/findings; \
	  echo "fuzz_$$t for $(FUZZ_SECONDS) s"; \
	  $(FUZZ_BUILD)/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=2560 -max_len=100000 \
	    -artifact_prefix=$(FUZZ_BUILD)/findings/ -print_final_stats=1 $(FUZZ_BUILD)/corpus/$$t test/fuzz/corpus/$$t \
	    2>&1 | grep -E '^(Done|stat::|==|SUMMARY|artifact)' || exit 1; \
	done

# ThreadSanitizer on the RT hand-off (test/tsan), against the main build's model libraries.
TSAN_BUILD = build-tsan
tsan-build: build
	@if [ -n "$(SKIP_SANITIZER_TREES)" ]; then exit 0; fi; \
	cmake -S test/tsan -B $(TSAN_BUILD) -DVT_MAIN_LIB=$(CURDIR)/$(BUILD)/devel/lib > $(TSAN_BUILD).configure.log 2>&1 \
	  || { cat $(TSAN_BUILD).configure.log; exit 1; }; \
	cmake --build $(TSAN_BUILD) -j$(JOBS) -- --no-print-directory

test: build fuzz-build tsan-build
	@rm -rf $(BUILD)/test_results
	@cmake --build $(BUILD) --target tests -j$(JOBS) -- --no-print-directory
	@# catkin caches the test environment at configure time, before the first build made the
	@# devel space's Python messages: configure again so rostest's Python nodes can import them.
	@cmake $(BUILD) > /dev/null
	@echo "running tests (log: $(BUILD)/run_tests.log)"
	@$(SETUP) && VT_FUZZ_BUILD=$(if $(SKIP_SANITIZER_TREES),,$(CURDIR)/$(FUZZ_BUILD)) \
	  VT_TSAN_BUILD=$(if $(SKIP_SANITIZER_TREES),,$(CURDIR)/$(TSAN_BUILD)) cmake --build $(BUILD) --target run_tests \
	  -- --no-print-directory -k > $(BUILD)/run_tests.log 2>&1 || true
	@catkin_test_results $(BUILD)/test_results > $(BUILD)/catkin_test_results.log; rc=$$?; \
	  grep -v '^Summary' $(BUILD)/catkin_test_results.log | grep -v '^$$' || true; \
	  echo "catkin_test_results: exit $$rc"; \
	  /usr/bin/python3 scripts/test_summary.py $(BUILD)/test_results $(EXPECTED_RESULTS); rc2=$$?; \
	  exit $$(( rc != 0 || rc2 != 0 ))

# The whole suite built with AddressSanitizer and UndefinedBehaviorSanitizer, in build-asan/
# (leak reports off: ROS's own libraries keep singletons to exit; the VM test is skipped, its
# initramfs has no sanitizer runtime; VT_SANITIZED=1 drops the checks that the slower
# instrumented node keeps real-time pace; the fuzzers and the ThreadSanitizer tree are
# sanitizer builds of their own, run by `make test`, skipped here).
ASAN_FLAGS = -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
test-asan:
	@ASAN_OPTIONS=detect_leaks=0:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 VT_SKIP_VM=1 VT_SANITIZED=1 \
	  $(MAKE) --no-print-directory test BUILD=build-asan SKIP_SANITIZER_TREES=1 \
	  CMAKE_EXTRA='-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$(ASAN_FLAGS)" -DCMAKE_C_FLAGS="$(ASAN_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(ASAN_FLAGS)" -DCMAKE_SHARED_LINKER_FLAGS="$(ASAN_FLAGS)"'

# The node in realtime mode for SOAK_MINUTES (default 10) with CAN in memory and record.launch,
# then `valvetrain run` in the CAN VM for SOAK_VM_SECONDS: memory, lost samples, counters
# (scripts/soak.py; figures in out/soak/soak.json and the README's "Reliability").
SOAK_MINUTES ?= 10
SOAK_VM_SECONDS ?= 60
soak: build
	@$(SETUP) && .venv/bin/python scripts/soak.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml out/soak \
	  --minutes $(SOAK_MINUTES) --vm-seconds $(SOAK_VM_SECONDS)

# Speed, measured side by side in one run (never asserted in a test). Writes bench/results.json.
# The seed paper's figures and claims with computed verdicts, into docs/reproduction (commit it).
reproduce: build
	@$(SETUP) && .venv/bin/python scripts/reproduce.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml docs/reproduction

# Solid against hollow camshaft and a fourth journal (reference model), into docs/design_study.
study: build
	@/usr/bin/python3 scripts/design_study.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml docs/design_study

# The real-time model's peaks against the reference's over FIDELITY_REVOLUTIONS cam revolutions
# with their standard errors, eight elements at 700, 900 and 1100 r/min (about twenty minutes, the
# reference runs), into docs/fidelity (commit it); FIDELITY_ARGS='--reuse-reference' keeps the
# reference runs of an earlier call when the reference model is unchanged. Then the valve
# acceleration's synchronous cycle, In.2 at 700 r/min (docs/fidelity/valve_acceleration.png), and
# over issue 4's matrix (three speeds, In.2 alone and all eight), with and without the landing
# base (docs/fidelity/valve_acceleration_matrix*.md; their reference runs kept the same way), and
# the peaks with the landing base (docs/fidelity/landing_base, from the same reference runs).
FIDELITY_REVOLUTIONS ?= 12
fidelity: build
	@$(SETUP) && .venv/bin/python scripts/fidelity_study.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml docs/fidelity \
	  --revolutions $(FIDELITY_REVOLUTIONS) --work $(BUILD)/fidelity_runs $(FIDELITY_ARGS)
	@.venv/bin/python scripts/fidelity_study.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml docs/fidelity/landing_base \
	  --revolutions $(FIDELITY_REVOLUTIONS) --work $(BUILD)/fidelity_runs --reuse-reference \
	  --realtime-args "--landing-cutoff-hz 20000"
	@.venv/bin/python scripts/valve_acceleration_cycle.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml \
	  docs/fidelity/valve_acceleration.png --work $(BUILD)/fidelity_runs/valve_acceleration
	@.venv/bin/python scripts/valve_acceleration_matrix.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml \
	  docs/fidelity/valve_acceleration_matrix.md --work $(BUILD)/fidelity_runs/matrix $(filter --reuse-reference,$(FIDELITY_ARGS))
	@.venv/bin/python scripts/valve_acceleration_matrix.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml \
	  docs/fidelity/valve_acceleration_matrix_landing.md --work $(BUILD)/fidelity_runs/matrix --reuse-reference \
	  --realtime-args "--landing-cutoff-hz 20000"

bench: build
	@cmake --build $(BUILD) --target bench_reference bench_reduced_element bench_models bench_cutoff bench_rt_node bench_compare -j$(JOBS) -- --no-print-directory
	@mkdir -p bench
	@echo "the two models side by side (default engine, eight elements, 1100 r/min):"
	@$(BUILD)/devel/lib/valvetrain_hil/bench_models config/engine_4cyl_diesel.yaml bench/results.json
	@valgrind --tool=callgrind --callgrind-out-file=$(BUILD)/bench_callgrind.out '--toggle-collect=*callgrind_sample_loop*' \
	  $(BUILD)/devel/lib/valvetrain_hil/bench_models --callgrind-loop config/engine_4cyl_diesel.yaml 1000 > $(BUILD)/bench_callgrind.log 2>&1 \
	  || { echo "callgrind failed: $(BUILD)/bench_callgrind.log"; exit 1; }
	@/usr/bin/python3 scripts/callgrind_per_sample.py $(BUILD)/bench_callgrind.out 1000 bench/results.json
	@$(BUILD)/devel/lib/valvetrain_hil/bench_reference config/engine_4cyl_diesel.yaml bench/results.json 0.01
	@echo "reduced element alone against the reference, In.2 at 700 r/min, rigid shaft, RK4:"
	@$(BUILD)/devel/lib/valvetrain_hil/bench_reduced_element config/engine_4cyl_diesel.yaml
	@echo "real-time model against its cut-off:"
	@$(BUILD)/devel/lib/valvetrain_hil/bench_cutoff config/engine_4cyl_diesel.yaml bench/results.json
	@/usr/bin/python3 scripts/plot_work_precision.py bench/results.json bench/work_precision.png
	@/usr/bin/python3 scripts/plot_cutoff_spectrum.py $(VALVETRAIN) config/engine_4cyl_diesel.yaml docs/realtime_cutoff_spectrum.png
	@$(BUILD)/devel/lib/valvetrain_hil/bench_rt_node config/engine_4cyl_diesel.yaml bench/results.json 60
	@echo "the comparison on an hour of a 20 kHz channel against merely reading it (rosbag C++ API):"
	@$(BUILD)/devel/lib/valvetrain_hil/bench_compare $(VALVETRAIN) bench/results.json $(BUILD)/bench_compare

# The default virtual sensors' frequency responses, into docs/virtual_sensors (commit them).
sensor-plots: build
	@$(VALVETRAIN) sensors config/virtual_sensors.yaml --config config/engine_4cyl_diesel.yaml --response $(BUILD)/sensor_response
	@/usr/bin/python3 scripts/plot_sensor_response.py $(BUILD)/sensor_response docs/virtual_sensors

# The frames' C code from config/valvetrain_hil.dbc (commit the result).
can-code: deps
	@scripts/generate_can_code.sh

clean:
	rm -rf $(BUILD) $(BUILD).configure.log $(FUZZ_BUILD) $(FUZZ_BUILD).configure.log $(TSAN_BUILD) $(TSAN_BUILD).configure.log out
