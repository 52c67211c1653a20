#!/usr/bin/env bash
# README command 2: set up (packages + build) and run the whole test suite through ctest, then
# an AddressSanitizer + UndefinedBehaviorSanitizer build (build-asan/) runs every test except the
# big physics-accuracy runs listed below (each repeats, at a larger size, code paths that smaller
# sanitized tests already run); any sanitizer report fails the test that triggered it. CI (.ci/run)
# runs both stages. Each stage prints its wall time and CPU seconds (user + sys of its children).
# Figures: README's CI paragraph. ctest starts one process per test (gtest_discover_tests); most
# of a short test's cost is that start, which is why tests/CMakeLists.txt keeps OpenImageIO (and
# its ~260 shared libraries) out of the executables whose tests read or write no image.
#   FACERAD_SANITIZERS=0 scripts/test.sh   skips the sanitizer stage (for a quick local run).
#   FACERAD_SANITIZE_ALL=1 scripts/test.sh runs the whole suite under the sanitizers too.
# Extra arguments go to both ctest runs (e.g. -R HostileMeshes; an -E of yours replaces the
# sanitizer stage's exclusions).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# cpu_now sets $cpu to the CPU seconds (user + sys) of this shell's finished children so far, from
# bash's `times` (run here, not in a $(...) subshell, whose children's times start at zero).
times_file="$(mktemp)"
trap 'rm -f "$times_file"' EXIT
cpu_now() {
  times >"$times_file"
  cpu=$(awk 'NR == 2 { t = 0; for (i = 1; i <= 2; ++i) { split($i, p, "m"); t += p[1] * 60 + p[2] } printf "%.0f", t }' "$times_file")
}
start=$SECONDS; cpu_now; cpu0=$cpu
"$root/scripts/setup.sh"
cpu_now; echo "test.sh: set-up and normal build took $((SECONDS - start)) s ($((cpu - cpu0)) CPU-s)" >&2
start=$SECONDS; cpu0=$cpu
(cd "$root/build" && ctest --output-on-failure -j 2 "$@")
cpu_now; echo "test.sh: normal suite passed in $((SECONDS - start)) s ($((cpu - cpu0)) CPU-s)" >&2

[ "${FACERAD_SANITIZERS:-1}" = 0 ] && exit 0

# Debug (assertions on) but -O1: at -O0 the path-tracer and radiosity tests run several times
# slower under ASan, and -O1 keeps every sanitizer check and usable stack traces. -g1 (line
# tables only) instead of -g: stack traces keep their functions, files and lines, only local
# variables' debug info goes, and it costs a quarter less CPU per file (test_hostile_meshes.cpp
# 37.1 -> 27.3 CPU-s, object 16.6 -> 6.8 MB; face_cluster_radiosity.cpp 44.9 -> 27.5). A unity
# build (batches of 8 files per target; the headers, gtest's and Eigen's above all, parsed once
# per batch: three tests/render files 37.9 -> 22.6 CPU-s at -g1); files whose file-local helpers
# clash with a batch neighbour's are listed in the CMakeLists.txt files (SKIP_UNITY_BUILD_INCLUSION).
# Configured every run, so an older build-asan/ picks up these flags. No benchmarks: ctest runs
# none of them.
start=$SECONDS; cpu_now; cpu0=$cpu
asan_dir="${FACERAD_ASAN_BUILD_DIR:-$root/build-asan}"
cmake -S "$root" -B "$asan_dir" -DCMAKE_BUILD_TYPE=Debug -DFACERAD_SANITIZE=ON -DFACERAD_BUILD_BENCH=OFF \
  -DCMAKE_UNITY_BUILD=ON "-DCMAKE_CXX_FLAGS_DEBUG=-g1 -O1" >/dev/null
cmake --build "$asan_dir" -j "${FACERAD_JOBS:-2}"
cpu_now; echo "test.sh: sanitizer build took $((SECONDS - start)) s ($((cpu - cpu0)) CPU-s)" >&2

# Not run under the sanitizers: the big physics-accuracy runs, each of which only repeats code
# paths that a smaller test in this stage already runs under the sanitizers (named after it).
# Seconds: the test under the sanitizers on a fresh clone of a23c900 under load (README).
sanitizer_skips=(
  # 189 s: near receivers gathering at their elements with Lambert's factor: ProgressiveCoincidentCopies
  # (slabs 1 cm apart) and Progressive.FurnaceStaysExactWhicheverShotsSplitTheReceivers (both budgets).
  'ProgressiveNearContact\.RoomMatchesThePathTracerAndTheLambertBound'
  # 167 s: progressive on the Cornell box with patches smaller than its faces: ProgressiveDisplay.
  # RenderCommandWritesTheProgressiveImage (the same box, --mesh-area patches, through the CLI).
  'ProgressiveCornell\.SurfaceMeansMatchThePathTracer'
  # 54 s: a solve with patches and one on subdivide_scene's triangles: ProgressiveDisplay.
  # RenderCommandWritesTheProgressiveImage and .SubdivideSceneKeepsAreaObjectsAndBoundsPatchSize,
  # Progressive.* (max_patch_area 0, the default).
  'ProgressiveDisplay\.SolvingOnPatchesAgreesWithInternalPatches'
  # 37 s: the furnace at the default split budget (now 1e-5): Progressive.FurnaceStaysExact*
  # solves the same furnace at budgets 1 and 0 (neither branch and both), and the default budget's
  # mix runs in Progressive.ReproducibleForAFixedSeed and ProgressiveDisplay's CLI test.
  'Progressive\.FurnaceEveryLeafIsEmissionOverOneMinusReflectance'
  # 36 s: progressive in the open room at 8 divisions (rays that escape): Progressive.
  # ReproducibleForAFixedSeed (the same room at 4, solved twice) and ProgressiveDisplay.
  # RenderCommandWritesTheProgressiveImage (the Cornell box, open at the front).
  'Progressive\.OpenSceneEnergyBalance'
  # 105 s: final gather and smooth display on the Cornell box: Gather.ShadowUmbra*, .PacketRays*,
  # .NoLightLeaksThroughAThinWall, GatherCurvedReceiver.*, Smooth.*.
  'Gather\.CornellBoxMatchesThePathTracerBetterThanFlatAndSoDoesSmooth'
  # 81 s: fcr's near-contact rule in the 2 cm lamp room: FcrNearContact.LampFacingTheCeiling* (the
  # same room) and .TwoSidedLampOneMillimetreUnderTheCeilingOfAFurnaceKeepsTheBalance.
  'FcrNearContact\.RoomMatchesThePathTracerAndTheLambertBound'
  # 66 s + 51 s: ../shared MGF scenes through fcr and the path tracer: MgfSharedScenes.* load and
  # tessellate the same files; fcr and the path tracer run on generated scenes in every other test.
  'MgfCompare\.ClassroomFcrMatchesThePathTracerPerSurface'
  'MgfCompare\.OfficeFcrMatchesThePathTracerPerSurface'
  # 5-15 s in Release (fcr at render's defaults, the path tracer at 1024 spp): Imprint.* runs the imprint on the same corridor, MgfSharedScenes.* loads it.
  'MgfCompare\.CorridorFcrMatchesThePathTracerPerSurface'
  # 17 s and 2.5 s in Release: the hospital's office and cube.mgf, as the three above (the same
  # comparison, the same reader and solver paths on other shared files).
  'MgfCompare\.HospitalFcrMatchesThePathTracerPerSurface'
  'MgfCompare\.CubeFcrMatchesThePathTracerPerSurface'
  # 4.5 CPU-s in Release (fcr at two ε and the path tracer at 512 spp, twice): a generated MGF
  # desk, the same reader, solver and gather paths as MgfReader.* and the smaller tests above.
  'MgfCompare\.KneeHoleConvergesInEpsilon'
  # 45 s: fcr on the Cornell box: Aov.LayersPresentSizedAndClusterIdsMatchTheClusterCommand (the
  # same box, fcr through the CLI), FcrPhysics.*.
  'FcrCornell\.SurfaceMeansMatchThePathTracerAndConverge'
  # 44 s: fcr and the path tracer through the CLI on a two-sided panel: TwoSided.* (the split, the
  # twins' shadows, the two-sided furnace), PathTracer.TwoSidedSurfacesReflectAndEmitOnBothSides,
  # CliRender.* and HostileMeshes.* (both methods through the CLI).
  'TwoSidedCli\.FcrMatchesThePathTracerOnBothSidesOfATwoSidedPanel'
  # 35 s: fcr, progressive and the path tracer on a scene with a copied floor through the CLI:
  # CoincidentCopiesCli.InfoCountsTheCopies and .PathTracerCountsACopiedLampOnce (the merge
  # through the CLI), FcrCoincidentCopies, ProgressiveCoincidentCopies, CoincidentFaces.*.
  'CoincidentCopiesCli\.RadiosityMatchesThePathTracerOnASceneWithACopiedFloor'
  # 30 s: the volume hierarchy on the Cornell box: VolumeClustering.FurnaceEveryLeaf* (same solver)
  # and .TreeCoversEveryFaceWithNestedRangesAndBoxes.
  'VolumeClustering\.CornellSurfaceMeansMatchThePathTracer'
  # 124 s (fresh clone of 7b89700, 7.5 s in Release): the ring in a furnace room at five link
  # seeds and two penalties: FcrCurvedReceiver.KnotInFurnaceRoomIsNotDark and
  # GatherCurvedReceiver.* run the same near-field pair links into curved cluster receivers.
  'FcrCurvedReceiver\.RingInFurnaceRoomGetsCloserToExactWhenRefined'
)
skip_regex="^($(IFS='|'; echo "${sanitizer_skips[*]}"))\$"
skipped="${#sanitizer_skips[@]} physics-accuracy runs skipped"
if [ "${FACERAD_SANITIZE_ALL:-0}" = 1 ]; then skip_regex='^$'; skipped="none skipped"; fi

# Any report is fatal (halt_on_error; UBSan is also built with -fno-sanitize-recover). Leak
# checking needs ptrace-free LeakSanitizer; some containers forbid it, so probe it first.
leaks=1
if ASAN_OPTIONS=detect_leaks=1 "$asan_dir/facerad" --version 2>&1 | grep -q "LeakSanitizer has encountered a fatal error"; then
  echo "test.sh: LeakSanitizer does not work here (ptrace/container); running without leak checks" >&2
  leaks=0
fi
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=$leaks:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
start=$SECONDS; cpu_now; cpu0=$cpu
(cd "$asan_dir" && ctest --output-on-failure -j 2 --timeout 1800 -E "$skip_regex" "$@")
cpu_now; echo "test.sh: sanitizer suite ($skipped) passed in $((SECONDS - start)) s ($((cpu - cpu0)) CPU-s)" >&2
