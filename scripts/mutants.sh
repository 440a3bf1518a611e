#!/usr/bin/env bash
# Mutation testing of tephra's physics code (issue 22 item 4) with cargo-mutants
# (`cargo install cargo-mutants --locked`), configured by mutants.toml. Not run by CI.
# Usage: scripts/mutants.sh PACKAGE [cargo-mutants args]   (from the repository root)
#   scripts/mutants.sh tephra-fem                       # element/, assembly.rs, solver/
#   scripts/mutants.sh tephra-fem -F 'fem/src/element/'  # one directory
#   scripts/mutants.sh tephra-dem                       # contact/, materials, integrator, walls
# Results: out/mutants-PACKAGE/mutants.out/{caught,missed,timeout,unviable}.txt
set -euo pipefail
PACKAGE=${1:?usage: scripts/mutants.sh PACKAGE [cargo-mutants args]}
shift
mkdir -p "out/mutants-$PACKAGE"
exec nice -n 19 cargo mutants --config mutants.toml --package "$PACKAGE" --jobs 1 \
  --output "out/mutants-$PACKAGE" "$@"
