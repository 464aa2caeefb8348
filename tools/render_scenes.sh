#!/usr/bin/env bash
# Renders every shipped scene from its camera into results/renders/ (gisim render SCENARIO: one
# frame's photon map traced here over the whole scene, seed and bounce limit from the scenario).
# Analytic scenes (black floors) are shown in the irradiance view.
set -euo pipefail
cd "$(dirname "$0")/.."
gisim=${GISIM:-$( [ -x build-nocuda/sim/gisim ] && echo build-nocuda/sim/gisim || echo build/sim/gisim )}
dest=results/renders
mkdir -p "$dest"
for s in physical_cornell_gigabit physical_cornell_spheres_gigabit physical_specular_room_gigabit; do
  "$gisim" render "scenarios/$s.json" --photons 200000 --k 50 --out "$dest/${s%_gigabit}.png"
done
for f in scenarios/analytic_*.json; do
  s=$(basename "$f" .json)
  "$gisim" render "$f" --photons 200000 --k 50 --irradiance --out "$dest/$s.png"
done
