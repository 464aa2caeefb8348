#!/usr/bin/env bash
# Installs the Debian 12 packages gisim needs, skipping those already present (idempotent).
#   tools/install_deps.sh           what building, running and testing gisim needs
#   tools/install_deps.sh --bench   also the benchmarks' comparison libraries (Embree 3, nanoflann),
#                                   so bench_bounce, bench_knn and bench_kdtree print their ratios;
#                                   reconfigure afterwards (tools/build.sh) so CMake finds them
#   tools/install_deps.sh --slurm   also Slurm and munge (slurm-wlm, munge), for the test that runs
#                                   tools/slurm_shards.sh on a one-node cluster it starts itself
#                                   (ctest -R real_one_node_cluster; it is skipped without them)
#   tools/install_deps.sh --help    this text
# Exit status: 0 all present or installed, 64 an unknown argument; else apt-get's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
packages=(build-essential cmake pkg-config git
          libsimgrid-dev mpich libmpich-dev libglm-dev catch2 nlohmann-json3-dev libcli11-dev
          librandom123-dev libtinyobjloader-dev libstb-dev libgsl-dev libjemalloc2 python3 python3-matplotlib python3-numpy python3-scipy
          python3-pandas python3-pytest python3-jsonschema pajeng chromium
          clang-format)
case "${1:-}" in
  "") ;;
  --bench) packages+=(libembree-dev libnanoflann-dev) ;;
  --slurm) packages+=(slurm-wlm munge) ;;
  -h|--help) tool_help "$0"; exit 0 ;;
  *) usage_error "unknown argument '$1' (--bench or --slurm)" ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -q
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
