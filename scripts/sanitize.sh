#!/usr/bin/env bash
# The sanitizer stage: the test binary, the CLI and the libraries (not the benchmarks, the Python
# module or the MPI driver) built with clang at -O1, each build in its own folder so that neither
# rebuilds the other's objects nor the Release build's:
#   asan   AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer): the whole suite, then a
#          short run of every libFuzzer target (fuzz/, built in the same folder: its libraries carry
#          libFuzzer's coverage hooks, which cost the tests little and save a third build)
#   tsan   ThreadSanitizer: the threaded tests
# Any finding fails the stage. Run as root on Debian 12 (installs clang).
#   bash scripts/sanitize.sh [asan|tsan|all]     (default: all)
#   SAUNTER_FUZZ_SECONDS=600 bash scripts/sanitize.sh asan   (a longer fuzzing run)
set -euo pipefail
cd "$(dirname "$0")/.."
stage="${1:-all}"
case "$stage" in asan|tsan|all) ;; *) echo "sanitize.sh: stage '$stage' is not asan, tsan or all" >&2; exit 2 ;; esac

packages=(clang libclang-rt-14-dev llvm)
bash scripts/install-missing.sh "${packages[@]}"

# $1 build folder, $2 sanitizer flags, then extra cmake arguments.
configure() {
  local dir="$1" flags="$2"
  shift 2
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 -fno-omit-frame-pointer $flags" \
      -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" \
      -DSAUNTER_BUILD_BENCHMARKS=OFF -DSAUNTER_BUILD_PYTHON=OFF -DSAUNTER_WITH_MPI=OFF \
      -DSAUNTER_SIMD_TARGETS=avx2 "$@" > "$dir.configure.log"
  fi
}

# Golden outputs (the CLI's and the application layer's) and the shipped policy's reproduction are
# promises of the reference (Release, GCC) build: another compiler rounds differently. The install
# tests build a consumer. simd_dispatch reads the Release binaries' instructions, not memory. These
# stages build one SIMD kernel (SAUNTER_SIMD_TARGETS=avx2): the memory and race checks need its
# code once, not once per instruction set.
not_reference='simd_dispatch|GoldenCli|WritesWhatTheCliWrites|IsTheRecordedRun|ShippedPolicyCli|install\.|docs_tables'
# End-to-end runs and numerical trust tests that take minutes under ASan and whose code is run by
# smaller tests of the stage (times under ASan on the 2-core machine; docs/reliability.md). The
# memory checks need each code path once, not each study of it twice:
# - the quick study through the CLI (11 min; StudyJob.WritesTheReport runs a tiny study in-process,
#   report included), a stopped study resumed (4 min) and a tiny study stopped at each of its 30
#   boundaries (StudyCli's signal test and the stages' own resume tests run the same code);
# - the plotting docs (5 min; the PlotKind tests draw every figure);
# - the lock-step learning study run twice (the other LearningStudyCli tests), training on rough
#   ground with a resume (53 s; ApexLockstepOnRoughGround trains there, ResumeContinuesTheRun resumes)
#   and a bit-for-bit resume of an interrupted run (67 s; the same resume code);
# - the bad-input sweep over every value flag (3 min; the hand-written BadInput cases stay, and the
#   cli_arguments fuzz target runs the same parsers);
# - a rough basin map resumed only on the same ground (170 s; BasinCli's Ctrl-C resume and the
#   RoughBasinMap tests stay), the rough-terrain comparison (127 s; evaluate's rough-terrain walks and
#   the comparison's other tests stay);
# - the orbit diagram on lanes against the scalar walk (114 s; the cell maps' and evaluations' lane
#   tests run the same ensemble code);
# - the metastability methods' agreement on the 3-D sections (the rimless wheel's agreement and the
#   chain tests stay), the bootstrap's coverage over 1,000 trials (the other statistics tests stay),
#   the gain-scheduled energy law's claim (60 s; the energy-best tests stay);
# - every command on a full disk (fault.disk_full: 100-odd runs; AFailedWrite* and OutputSet.* run
#   the same error paths);
# - the design map's trust tests: at eight radii, the PD curve's critical multiplier, the turning PD
#   curve, the torus/fold curves, the thread-count run, the PD-torus meeting and the normal form
#   against the period-2 branch (7 min together; a design map costs about a hundred times its
#   Release time under ASan + UBSan, as Eigen's small fixed-size kernels are no longer inlined):
#   DesignMapCli runs the curve code through the CLI, the tiny study's design stage in-process,
#   Codim2TestFunctions and PdNormalForm the detections and the normal form on maps known in closed
#   form, and TSan the thread-count test;
# - the learning study on rough ground with the terrain in the runs' identity (the rough task's MFPT
#   test trains there through the same code), and the study-statistics figures (three tiny learning
#   studies; the LearningStatistics tests compute their files, and the figure code is string
#   building that PlotKind's other kinds run);
# - the study on rough ground (StudyJob.RoughGround: a tiny study twice, about 200 s; each stage's
#   terrain path runs in the stage through its command's own rough-terrain tests, and the study's
#   pipeline through StudyJob.WritesTheReportAndReusesItsStages);
# - the figures of the three design-map kinds (PlotKind .../design_map_*: 9 min together, each
#   computing a design map first; the other kinds run the same plot code, Release draws these);
# - numerical agreements and thread-count runs whose code smaller tests of the stage run: the
#   metastability job's two methods on the rimless wheel (97 s; the chain's own rimless test stays),
#   the energy law's passive fixed points over slope (26 s), the basin sweep's and the cell map's
#   thread counts (38 s; TSan runs both), the cell map's agreement over every lane count (45 s;
#   CellMapping.ASliceOfTheArcFootSection maps on lanes), and the learning study's summary through the CLI (49 s;
#   LearningTables writes the same files in-process, AnInterruptedStudyResumes runs the CLI).
too_long='StratifiedBootstrap\.IqmIntervalCovers|StudyCli\.QuickStudy|StudyJob\.RoughGround|StudyJob\.AStoppedStudy|StudyJob\.AStopAtEachBoundary|plotting_docs|LearningStudyCli\.Lockstep|BadInputPerCommand|MethodAgreement|BifurcationCurve\.(PeriodDoubling|TorusAndFold|ResultsDoNotDepend|PdAndTorus|PassesThrough|PdCurveTurnsBack|PdNormalForm)|PlotKind\.DrawsANonBlankFigureWithItsScript/(design_map_|study_statistics|study_profiles|study_curve_statistics)|LearningStudyCli\.TrainsOnRoughGround|MetastabilityJob\.MonteCarloAndChainAgreeOnTheRimlessWheel|EnergyBaseline\.ThePassiveGaitOfEverySlope|BasinSweep\.TheThreadCountChangesNothing|CellMapping\.TheThreadCountDoesNotChange|CellMapping\.MapsOnEnsembleLanesAgree|LearningStudyCli\.WritesSummaryAndCurves|BasinCli\.ARoughMapResumes|CompareCli\.OnRoughTerrain|OrbitDiagram\.SlopesOnEnsembleLanes|TrainCli\.(AnInterruptedRunResumes|TrainsOnRoughGround)|EnergyBaseline\.GainScheduledEnergyBest|fault\.disk_full'
# The TSan stage's binary holds the threaded tests' files; these tests of theirs run no threads of
# their own and take minutes there (the numerical trust tests beside the thread-count ones).
tsan_serial='BifurcationCurve\.(PeriodDoubling|PassesThrough|TorusAndFold|PdAndTorus|PdCurveTurnsBack|PdNormalForm)|StratifiedBootstrap\.IqmIntervalCovers'

if [ "$stage" = asan ] || [ "$stage" = all ]; then
  flags="-fsanitize=address,undefined -fno-sanitize-recover=all"
  configure build-asan "$flags -fsanitize=fuzzer-no-link" -DSAUNTER_BUILD_FUZZERS=ON \
    -DSAUNTER_FUZZ_SECONDS="${SAUNTER_FUZZ_SECONDS:-15}"
  cmake --build build-asan -j "$(nproc)"
  # Uses of a returned function's locals are caught where hostile input flows, by the fuzz runs
  # (fuzz/CMakeLists.txt sets detect_stack_use_after_return; each run has a fixed time, so the check
  # costs them executions, not time); over the suite its fake stacks cost about 16% (a design map:
  # 93 s against 111 s of CPU).
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -E "$not_reference|$too_long" -LE fuzz --timeout 900
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -L fuzz
fi

if [ "$stage" = tsan ] || [ "$stage" = all ]; then
  configure build-tsan "-fsanitize=thread" -DSAUNTER_TESTS_THREADED_ONLY=ON
  cmake --build build-tsan -j "$(nproc)" --target saunter_tests saunter
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
  # The test binary holds the threaded tests alone (SAUNTER_TESTS_THREADED_ONLY): thread counts
  # that must not change results, the threaded trainer and its replay, SIMD lanes, the parallel
  # loop, basins, orbit diagrams, evaluations, design-map curves, the bootstrap over seeds, the
  # metastability walks and chain, stops by signal and output locks. Left out: the
  # lock-step runs (single-threaded by design), the scripted tests and the install tests (no sanitized
  # code of theirs).
  ctest --test-dir build-tsan --output-on-failure -j "$(nproc)" --timeout 900 -E "Lockstep|layering|simd_dispatch|plotting_docs|docs_tables|install\\.|fault\\.disk_full|$tsan_serial"
fi
