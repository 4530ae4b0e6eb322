#!/bin/bash
# Packs what the drape benchmark needs on the GPU machine of the `device` tool, in two folders
# that travel in two calls back to back (a call carries at most 64 MiB with the tree):
#
#   bash bench/device/kit.sh BODIES_DIR        # BODIES_DIR: bench/corpus_bodies.py's output
#   call 1: carry [".device/w1"]  command: mkdir -p /tmp/parts && cp .device/w1/* /tmp/parts/
#   call 2: carry [".device/w2"]  command: bash bench/device/run.sh "STEP ARGS" ...
#
# .device/w1: the first part of Warp (its wheel unpacked, without the examples, the tests and the
# CPU compiler, as one xz stream: 83 MB in two parts) and newton's wheel. .device/w2: the second
# part, Warp's CPU compiler on its own (newton colours the graph on the CPU), shapely, and the
# corpus with the bodies (../shared does not travel). The device has numpy, scipy and PyYAML.
set -euo pipefail
bodies=${1:?usage: bench/device/kit.sh BODIES_DIR}
root=$(git rev-parse --show-toplevel)
shared=$root/../shared
cd "$root"
grep -qx '/.device/' .git/info/exclude 2>/dev/null || echo '/.device/' >> .git/info/exclude
rm -rf .device/w1 .device/w2 .device/kit
mkdir -p .device/w1 .device/w2 .device/kit/dl .device/kit/warp .device/kit/pack/shared/bodies \
  .device/kit/pack/shared/garmentcode/bodies
plat="--platform manylinux_2_28_x86_64 --platform manylinux_2_24_x86_64 --platform manylinux_2_17_x86_64"
python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp $plat \
  -d .device/kit/dl warp-lang==1.19.0 newton==1.8.0 shapely==2.2.0
(cd .device/kit/warp && python3 -m zipfile -e ../dl/warp_lang-*.whl . && rm -rf warp/examples warp/tests &&
  mv warp/bin/warp-clang.so ../warp-clang.so)
tar -C .device/kit/warp -cf - . | xz -T0 -6 > .device/kit/warp.tar.xz
split -b 50m -d .device/kit/warp.tar.xz .device/kit/warp.part
[ ! -e .device/kit/warp.part02 ] || { echo "Warp packs into more than two parts: a third call is needed" >&2; exit 1; }
mv .device/kit/warp.part00 .device/w1/ && mv .device/kit/warp.part01 .device/w2/
sha256sum .device/kit/warp.tar.xz | cut -d' ' -f1 > .device/w2/warp.sha
xz -T0 -6 -c .device/kit/warp-clang.so > .device/w2/warp-clang.so.xz
mv .device/kit/dl/newton-*.whl .device/w1/ && mv .device/kit/dl/shapely-*.whl .device/w2/
cp "$bodies"/*.obj .device/kit/pack/shared/bodies/
cp "$shared/garmentcode/bodies/mean_all.obj" .device/kit/pack/shared/garmentcode/bodies/
cp -r "$shared/corpus" .device/kit/pack/shared/
tar -C .device/kit/pack -cJf .device/w2/shared.tar.xz shared
# Warp's kernel cache from an earlier machine (run.sh's "kcache" step; save its $OUT/kcache.tar.xz
# as .device/kcache.tar.xz): a fresh machine loads it instead of compiling for about 90 s
[ ! -f .device/kcache.tar.xz ] || cp .device/kcache.tar.xz .device/w2/
rm -rf .device/kit
du -sh .device/w1 .device/w2
