#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The Debian packages of this build (`cpack -G DEB`, packaging/debian.cmake): their names,
# fields and dependencies, and that apt-get resolves them (simulated); what each holds
# (and that no file is in both); then, unpacked into an empty root (dpkg-deb -x: this
# machine's packages are left alone), the packaged
# xplore passes `xplore check` on every first-party plugin with nothing of the build
# tree, and the example third-party explorer builds against the packaged SDK and passes
# its conformance tests through the packaged kernel.
#   packages.sh BUILD_DIR SOURCE_DIR WORK_DIR PLUGIN_FILE...   (the build's plugin .so names)
set -euo pipefail
build=$1 src=$2 work=$3
shift 3
plugins=("$@")
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work"
t0=$SECONDS

# cpack installs the build's components into its own staging folder: the build is reused
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/cpack" >"$work/cpack.log" 2>&1 ||
  fail "cpack: $(tail -n 20 "$work/cpack.log")"
version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
arch=$(dpkg --print-architecture)
runtime=$work/cpack/xplore_${version}-1_${arch}.deb
sdk=$work/cpack/xplore-sdk_${version}-1_${arch}.deb
[[ -f $runtime && -f $sdk ]] || fail "expected $(basename "$runtime") and $(basename "$sdk"), got: $(ls "$work/cpack")"
echo "built $(basename "$runtime") ($(du -k "$runtime" | cut -f1) KiB) and $(basename "$sdk") ($(du -k "$sdk" | cut -f1) KiB) in $((SECONDS - t0)) s"

field() { dpkg-deb --field "$1" "$2"; }
[[ $(field "$runtime" Package) == xplore && $(field "$sdk" Package) == xplore-sdk ]] || fail "package names"
[[ $(field "$runtime" Version) == "$version-1" ]] || fail "version $(field "$runtime" Version)"
depends=$(field "$runtime" Depends)
sdk_depends=$(field "$sdk" Depends)
echo "xplore Depends: $depends"
echo "xplore Recommends: $(field "$runtime" Recommends)"
echo "xplore-sdk Depends: $sdk_depends"
echo "xplore-sdk Recommends: $(field "$sdk" Recommends)"
for dep in libc6 libstdc++6 libgcc-s1; do
  [[ $depends == *"$dep "* || $depends == *"$dep," || $depends == *"$dep" ]] || fail "xplore should depend on $dep"
done
[[ $depends != *xplore* ]] || fail "xplore depends on itself: $depends"
[[ $sdk_depends == *"xplore (= $version-1)"* && $sdk_depends == *libgtest-dev* ]] || fail "xplore-sdk's dependencies"
[[ $(field "$runtime" Description | head -n 1) == *"kernel and first-party plugins" &&
   $(field "$sdk" Description | head -n 1) == *"SDK for plugin authors" ]] || fail "summaries: $(field "$runtime" Description | head -n 1)"
# apt resolves both packages' dependencies from this machine's package lists, as
# `apt-get install ./xplore_*.deb ./xplore-sdk_*.deb` would (simulated: nothing is
# installed; where the lists are missing, apt says what it cannot find)
if command -v apt-get >/dev/null; then
  apt-get install --simulate --no-install-recommends "$runtime" "$sdk" >"$work/apt-simulate.log" 2>&1 ||
    fail "apt-get cannot install the packages here: $(grep -E '^E:|Depends|Unable' "$work/apt-simulate.log" | head -n 10)"
  grep -q '^Inst xplore ' "$work/apt-simulate.log" && grep -q '^Inst xplore-sdk ' "$work/apt-simulate.log" ||
    fail "apt-get would not install both packages: $(tail -n 10 "$work/apt-simulate.log")"
  echo "apt-get install (simulated) resolves both packages: $(grep -c '^Inst ' "$work/apt-simulate.log") packages to install"
fi

# libxplore_sdk's shlibs entry, for the packages of plugins that link it
shlibs=$(dpkg-deb --ctrl-tarfile "$runtime" | tar -xO ./shlibs)
[[ $shlibs == "libxplore_sdk ${version%.*} xplore (>= $version)" ]] || fail "shlibs: $shlibs"

# what each package holds
dpkg-deb -c "$runtime" | awk '{print $6}' | sed 's|^\./|/|' | grep -v '/$' | sort >"$work/runtime.files"
dpkg-deb -c "$sdk" | awk '{print $6}' | sed 's|^\./|/|' | grep -v '/$' | sort >"$work/sdk.files"
has() { grep -qx "$2" "$work/$1.files" || fail "$1 package lacks $2"; }
has runtime /usr/bin/xplore
has runtime "/usr/lib/libxplore_sdk.so.$version"
has sdk /usr/include/xplore/plugin.h
has sdk /usr/include/xplore/testing/conformance.h
has sdk /usr/lib/libxplore_sdk.so
has sdk /usr/lib/libxplore_conformance.a
has sdk /usr/lib/cmake/xplore/xploreConfig.cmake
has sdk /usr/lib/cmake/xplore/xploreTargets.cmake
has sdk /usr/lib/cmake/xplore/XploreHelpers.cmake
((${#plugins[@]} > 0)) || fail "the build has no plugins"
for so in "${plugins[@]}"; do has runtime "/usr/lib/xplore/plugins/$so"; done
packaged=$(grep -c '^/usr/lib/xplore/plugins/[^/]*\.so$' "$work/runtime.files")
[[ $packaged == "${#plugins[@]}" ]] || fail "$packaged plugins packaged, the build makes ${#plugins[@]}: ${plugins[*]}"
if [[ " ${plugins[*]} " == *" xplore_mujoco.so "* ]]; then
  for model in "$src"/plugins/envs/mujoco/models/*.xml; do
    has runtime "/usr/lib/xplore/plugins/mujoco_models/$(basename "$model")"
  done
  [[ $depends == *libmujoco* ]] || fail "the MuJoCo plugin is packaged but xplore does not depend on libmujoco: $depends"
fi
! grep -q '^/usr/include/' "$work/runtime.files" || fail "headers in the runtime package"
! grep -q '\.a$' "$work/runtime.files" || fail "a static library in the runtime package"
both=$(comm -12 "$work/runtime.files" "$work/sdk.files")
[[ -z $both ]] || fail "files in both packages: $both"
echo "xplore: $(wc -l <"$work/runtime.files") files (${#plugins[@]} plugins); xplore-sdk: $(wc -l <"$work/sdk.files") files"

# unpacked into an empty root, without the build tree: every first-party plugin passes
# every conformance suite through the packaged kernel
root=$work/root
dpkg-deb -x "$runtime" "$root"
dpkg-deb -x "$sdk" "$root"
xplore=$root/usr/bin/xplore
unset XPLORE_PLUGIN_PATH LD_LIBRARY_PATH
grep -q "libxplore_sdk.so.* => $root/usr/bin/../lib/" <<<"$(ldd "$xplore")" || fail "the packaged xplore loads another libxplore_sdk: $(ldd "$xplore" | grep xplore)"
"$xplore" plugins >"$work/plugins.txt" 2>&1 || fail "xplore plugins: $(cat "$work/plugins.txt")"
loaded=$(awk '$1 == "plugin" { print $NF }' "$work/plugins.txt")
[[ $(wc -w <<<"$loaded") == "${#plugins[@]}" ]] || fail "the packaged xplore loads $(wc -w <<<"$loaded") plugins: $loaded"
for path in $loaded; do
  [[ $path == "$root/usr/"* ]] || fail "the packaged xplore loads a plugin from outside the package: $path"
done
for so in "${plugins[@]}"; do
  t=$SECONDS
  # gymnasium/Env-v0 hosts the Gymnasium env it is told to: one to check it on
  sets=()
  [[ $so == xplore_gymnasium.so ]] && sets=(--set gymnasium_id=CartPole-v1)
  "$xplore" check "$root/usr/lib/xplore/plugins/$so" "${sets[@]}" >"$work/check-$so.txt" 2>&1 ||
    fail "xplore check $so: $(tail -n 20 "$work/check-$so.txt")"
  echo "xplore check $so: $(tail -n 1 "$work/check-$so.txt") ($((SECONDS - t)) s)"
done

# the example third-party explorer against the packaged SDK (find_package(xplore) from
# the unpacked /usr), checked by the packaged kernel through its CTest test
cmake -S "$src/examples/third_party_explorer" -B "$work/example" -G Ninja -DCMAKE_PREFIX_PATH="$root/usr" \
  -DCMAKE_BUILD_TYPE=Release >"$work/example-configure.log" 2>&1 || fail "configure: $(tail -n 20 "$work/example-configure.log")"
grep -q "$root/usr/lib/cmake/xplore" "$work/example/CMakeCache.txt" || fail "the example found another xplore package"
cmake --build "$work/example" >"$work/example-build.log" 2>&1 || fail "build: $(tail -n 20 "$work/example-build.log")"
(cd "$work/example" && ctest --output-on-failure >"$work/example-ctest.log" 2>&1) || fail "$(cat "$work/example-ctest.log")"
grep -q "$xplore" "$work/example/CTestTestfile.cmake" || fail "the example's test does not run the packaged xplore"
echo "third-party explorer built against the packaged SDK and checked by the packaged kernel"
echo "packages: built, inspected, unpacked and checked in $((SECONDS - t0)) s"
