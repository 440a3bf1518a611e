#!/usr/bin/env bash
# Re-injects the seven bugs of issue 22 one at a time into a scratch worktree and runs the tests that
# must catch each (results in $logs/results.txt). Outside CI: each injection rebuilds the crate.
cd "${1:?usage: scripts/inject_bugs.sh WORKTREE (a scratch git worktree of this repo; its sources are mutated and restored)}"
logs=${2:-/tmp/inject_bugs}; mkdir -p "$logs"; out=$logs/results.txt; : > $out
inject() { # name file perl-substitution tests...
  local name=$1 file=$2 sub=$3; shift 3
  git checkout -q -- .
  perl -0pi -e "$sub" "$file"
  if git diff --quiet; then echo "$name: INJECTION DID NOT APPLY" >> $out; return; fi
  for t in "$@"; do
    pkg=${t%%:*}; tt=${t#*:}
    nice -n 5 cargo test -q -p $pkg --test $tt > $logs/$name.$tt.log 2>&1
    rc=$?
    res=$(grep -E "^test result" $logs/$name.$tt.log | tail -1)
    fails=$(grep -E "^    [a-z_]+$" $logs/$name.$tt.log | tr -d ' ' | tr '\n' ' ')
    echo "$name | $tt | rc=$rc | $res | failed: $fails" >> $out
  done
}
inject kt_half crates/dem/src/contact/normal.rs 's/r\.tangential_stiffness = 8\.0 \* c\.shear_eff/r.tangential_stiffness = 4.0 * c.shear_eff/' tephra-dem:tangential_oscillation tephra-dem:oblique_impact
inject plane_impulse_half crates/dem/src/simulation/wall_contacts.rs 's/wall\.impulse \+= h \* \(wall\.force/wall.impulse += 0.5 * h * (wall.force/; s/wall\.normal_impulse \+= h \* /wall.normal_impulse += 0.5 * h * /' tephra-dem:settled_bed tephra-dem:moving_walls
inject walls_material0 crates/dem/src/simulation/build.rs 's/let wm = materials\.material\(w\.material\);/let wm = materials.material(MaterialId(0));/' tephra-dem:dissimilar_materials
inject epsd_factor crates/dem/src/contact/rolling.rs 's/    2\.25 \* k_n \* mu/    0.5 * k_n * mu/' tephra-dem:rolling_friction
inject sjkr_ri crates/dem/src/contact/cohesion.rs 's/let d = r_i \+ r_j - overlap;\n(\s*)PI \/ 4\.0 \* \(r_i \+ r_j - d\) \* \(d \+ r_i - r_j\) \* \(d - r_i \+ r_j\) \* \(d \+ r_i \+ r_j\)/let d = r_i + r_i - overlap;\n$1PI \/ 4.0 * (r_i + r_i - d) * (d + r_i - r_i) * (d - r_i + r_i) * (d + r_i + r_i)/' tephra-dem:cohesion
inject cd_damping_sign crates/fem/src/solver/central_difference.rs 's/\*a \+= self\.damping\.beta \* b/*a -= self.damping.beta * b/; s/r\[i\] - ku\[i\] - self\.damping\.alpha/r[i] - ku[i] + self.damping.alpha/' tephra-fem:central_difference_damping
inject newmark_beta crates/fem/src/solver/newmark.rs 's/const BETA: f64 = 0\.25;/const BETA: f64 = 0.25 * 0.95;/' tephra-fem:newmark_amplification
git checkout -q -- .
echo done >> $out
