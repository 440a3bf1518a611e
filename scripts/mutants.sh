#!/usr/bin/env bash
# Mutation testing of tephra's physics code (issue 22 item 4) with cargo-mutants
# (`cargo install cargo-mutants --locked`), configured by mutants.toml. Not run by CI: the
# whole scope is 2487 mutants (af88078), each a rebuild of the mutated crate and its test targets
# (docs/mutants.md).
# Usage: scripts/mutants.sh AREA [cargo-mutants args]   (from the repository root)
#   AREA: dem-contact | dem-materials | dem-integrator | dem-walls
#         fem-element | fem-assembly | fem-solver
#   scripts/mutants.sh dem-materials                       # every mutant of materials.rs
#   scripts/mutants.sh dem-contact -F 'rolling_stiffness'  # a subset, by name
#   scripts/mutants.sh dem-walls --list                    # list, build nothing
# Each area runs only the test targets that exercise its code (the slow energy_ledger and
# settled_bed are left out). Results: $MUTANTS_OUT/AREA/mutants.out/{caught,missed,timeout,
# unviable}.txt, MUTANTS_OUT defaulting to ../mutants-out (outside the repository, so that a
# full disk or a `git clean` cannot take the results with the tree).
set -euo pipefail
AREA=${1:?usage: scripts/mutants.sh AREA [cargo-mutants args]}
shift
dem_tests_contact="restitution_table hertz_impact dissimilar_materials oblique_impact
  tangential_oscillation cohesion rolling_friction input_bounds"
case "$AREA" in
  dem-contact)
    package=tephra-dem; files=("crates/dem/src/contact/**/*.rs")
    tests=$dem_tests_contact ;;
  dem-materials)
    package=tephra-dem; files=(crates/dem/src/materials.rs)
    tests="input_bounds dissimilar_materials hertz_impact restitution_table" ;;
  dem-integrator)
    package=tephra-dem; files=(crates/dem/src/integrator.rs "crates/dem/src/integrator/**/*.rs")
    tests="hertz_impact restitution_table tangential_oscillation stability_bounds
      rolling_friction conservation" ;;
  dem-walls)
    package=tephra-dem; files=("crates/dem/src/walls/**/*.rs")
    tests="cylinder_walls moving_walls mesh_walls dissimilar_materials input_bounds
      plane_wall_velocity" ;;
  fem-element)
    package=tephra-fem; files=("crates/fem/src/element/**/*.rs")
    tests="patch_test gmsh_reader clamped_plate_tet10 calculix_plate tet_mass" ;;
  fem-assembly)
    package=tephra-fem; files=(crates/fem/src/assembly.rs)
    tests="patch_test calculix_plate clamped_plate_tet10 suddenly_applied_pressure tet_mass
      explicit_critical_time_step" ;;
  fem-solver)
    package=tephra-fem; files=("crates/fem/src/solver/**/*.rs")
    tests="newmark_amplification central_difference_damping rayleigh_damping
      suddenly_applied_pressure explicit_critical_time_step calculix_plate" ;;
  *) echo "unknown area $AREA" >&2; exit 2 ;;
esac
args=(--config mutants.toml --package "$package" --cargo-test-arg=--lib)
# MUTANTS_IN_PLACE=1 mutates this tree itself (a worktree kept for it, its target/ already
# built) instead of a copy that rebuilds every dependency; otherwise one copy at a time.
if [[ ${MUTANTS_IN_PLACE:-0} == 1 ]]; then args+=(--in-place); else args+=(--jobs 1); fi
for f in "${files[@]}"; do args+=(--file "$f"); done
for t in $tests; do args+=("--cargo-test-arg=--test=$t"); done
out=${MUTANTS_OUT:-../mutants-out}/$AREA
mkdir -p "$out"
# 5 other builds may share the cores: the lowest priority, never in place
exec nice -n 19 cargo mutants "${args[@]}" --output "$out" "$@"
