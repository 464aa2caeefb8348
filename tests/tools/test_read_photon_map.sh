#!/usr/bin/env bash
# tools/read_photon_map.py on a map gisim writes (a 1,000-photon frame of the point light over a
# plane): it reports the photons the sweep emitted and as many hits as the file holds records
# (its size less the 32-byte header, over 44 bytes a record: docs/photon_map_format.md), every one
# at bounce 1 (the black plane ends each photon at its first interaction). A cut
# file and a file that is no map exit 2 naming the file and what is wrong, with no traceback.
#   test_read_photon_map.sh GISIM
set -u
. "$(dirname "$0")/tool_test_lib.sh"
gisim=${1:?usage: test_read_photon_map.sh GISIM}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
s=$root/scenarios
printf '{"name": "one_map", "platform": "%s/../platforms/gigabit_beowulf.json", "scene": "%s/scenes/analytic_point_plane.json",
 "devices": {"master": "%s/../platforms/devices/cpu_core.json", "slave": "%s/../platforms/devices/gtx680.json"},
 "cycle": {"traffic": "physical", "variant": "blocking", "bounce_limit": 1, "frames": 1, "wire_format": "float", "seed": 1},
 "sweep": {"machines": [1], "photons": [1000]}, "outputs": {"photon_maps": true}}\n' "$s" "$s" "$s" "$s" > one_map.json
"$gisim" run one_map.json --output run > run.log 2>&1 || fail "gisim run: $(cat run.log)"
map=run/photon_maps/cell0.hits
if [ -s "$map" ]; then
  records=$(( ($(stat -c %s "$map") - 32) / 44 ))
  expect 0 "^$map: $records hits from 1000 emitted photons; stored power .* W \(RGB\); bounces \[0, $records\]$" -- \
    "$python" "$tools/read_photon_map.py" "$map"
  head -c $(( $(stat -c %s "$map") - 10 )) "$map" > cut.hits
  expect 2 "read_photon_map.py: error: cut.hits: header says $records hits, file holds" -- "$python" "$tools/read_photon_map.py" cut.hits
else
  fail "gisim wrote no $map"
fi
expect 2 "read_photon_map.py: error: one_map.json: not a version-1 gisim photon map" -- "$python" "$tools/read_photon_map.py" one_map.json
expect 2 "read_photon_map.py: error: MAP.hits none.hits: no such file" -- "$python" "$tools/read_photon_map.py" none.hits
for f in run.log; do grep -q Traceback "$f" && fail "a traceback in $f"; done
finish
