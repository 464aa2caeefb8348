#!/usr/bin/env bash
# Renders every shipped scene from its camera into results/renders/ (gisim render SCENARIO: one
# frame's photon map traced here over the whole scene, seed and bounce limit from the scenario).
# Analytic scenes (black floors) are shown in the irradiance view.
#   tools/render_scenes.sh           render them (gisim: $GISIM, else the source tree's build/sim/gisim)
#   tools/render_scenes.sh --help    this text
# Exit status: 0 done, 64 an argument given, 2 no gisim; else gisim's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; "") ;; *) usage_error "takes no arguments, got '$1'" ;; esac
gisim=$(locate_gisim render_scenes.sh) || exit $EXIT_BAD_INPUT
cd "$here/.."
dest=results/renders
mkdir -p "$dest"
for s in physical_cornell_gigabit physical_cornell_spheres_gigabit physical_specular_room_gigabit; do
  "$gisim" render "scenarios/$s.json" --photons 200000 --k 50 --out "$dest/${s%_gigabit}.png"
done
for f in scenarios/analytic_*.json; do
  s=$(basename "$f" .json)
  "$gisim" render "$f" --photons 200000 --k 50 --irradiance --out "$dest/$s.png"
done
