#!/bin/sh
# Runs in.oblique with LIGGGHTS 3.8 (Debian package `liggghts`) for the two set-ups of
# oblique_impact.rs at theta = 5, 15, 25, 30, 45, 60 degrees, dt = t_c/1000 (t_c the elastic
# Hertz duration of the normal approach, 2.943275 delta_max / v_n), and writes results.csv:
# setup,theta,dt,vx,vz,omegay (the rebound, from the last thermo line, after 3 t_c).
set -e
cd "$(dirname "$0")"
out=results.csv
echo "setup,theta,dt,vx,vz,omegay" > $out
for setup in alloy_on_rigid oxide_on_alloy; do
  case $setup in
    alloy_on_rigid) E1=70e9; nu1=0.33; rho1=2700; E2=1e30; nu2=0.33 ;;
    oxide_on_alloy) E1=380e9; nu1=0.23; rho1=4000; E2=70e9; nu2=0.33 ;;
  esac
  for theta in 5 15 25 30 45 60; do
    dt=$(python3 -c "
import math
R=0.0025; vn=3.9*math.cos(math.radians($theta))
y=1/((1-$nu1**2)/$E1+(1-$nu2**2)/$E2)
m=$rho1*4/3*math.pi*R**3
d=(15*m*vn**2/(16*y*math.sqrt(R)))**0.4
print('%.12e' % (2.943275*d/vn/1000))")
    liggghts -echo none -screen none -log log.tmp -in in.oblique -var E1 $E1 -var nu1 $nu1 \
      -var rho1 $rho1 -var E2 $E2 -var nu2 $nu2 -var theta $theta -var dt $dt -var nrun 3200 \
      >/dev/null
    last=$(awk '/Step/{on=1; next} /^Loop/{on=0} on && NF==4 {l=$0} END{print l}' log.tmp)
    echo "$setup,$theta,$dt,$(echo $last | awk '{print $2","$3","$4}')" >> $out
  done
done
rm -f log.tmp
cat $out
