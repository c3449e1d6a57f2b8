#!/usr/bin/env bash
# The installed package, as another project sees it:
#   install_test.sh BUILD_DIR SOURCE_DIR
# installs BUILD_DIR into a temporary prefix; builds and runs test/install_consumer against it with
# find_package(cacti), and a one-file consumer with pkg-config; runs an installed sample with no
# library path set; loads the installed plugin with gst-inspect-1.0 from the prefix; and builds
# the .deb with cpack, whose dependencies must be the Debian packages the binaries link.
set -euo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
work=$(mktemp -d "${TMPDIR:-/tmp}/cacti-install.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "install test: $*" >&2; exit 1; }
# The libopencv_cacti that binary $1 loads, as a real path.
loaded_cacti() { realpath "$(ldd "$1" | awk '/libopencv_cacti/ { print $3 }')"; }
unset LD_LIBRARY_PATH GST_PLUGIN_PATH GST_PLUGIN_PATH_1_0

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log" >&2; fail "cmake --install"; }
libdir=$(cd "$prefix" && ls -d lib* | head -1)
for f in "$libdir/cmake/cacti/cactiConfig.cmake" "$libdir/cmake/cacti/cactiConfigVersion.cmake" \
         "$libdir/cmake/cacti/cactiTargets.cmake" "$libdir/pkgconfig/cacti.pc" \
         include/opencv4/opencv2/cacti.hpp include/opencv4/opencv2/cacti/solver.hpp \
         bin/cacti_reconstruct bin/cacti_demo; do
    [ -e "$prefix/$f" ] || fail "missing $f under the prefix"
done
plugin=$(find "$prefix" -name libgstcacti.so)
[ -n "$plugin" ] || fail "no libgstcacti.so under the prefix"
case "$plugin" in "$prefix"/*) ;; *) fail "plugin outside the prefix: $plugin" ;; esac

# find_package(cacti) from a project of its own.
cmake -S "$src/test/install_consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_BUILD_TYPE=Release >"$work/consumer.log" 2>&1 || { cat "$work/consumer.log" >&2; fail "consumer configure"; }
cmake --build "$work/consumer" >>"$work/consumer.log" 2>&1 || { cat "$work/consumer.log" >&2; fail "consumer build"; }
"$work/consumer/consumer" || fail "the consumer built with find_package(cacti) failed"
installed_lib=$(realpath "$prefix/$libdir/libopencv_cacti.so")
[ "$(loaded_cacti "$work/consumer/consumer")" = "$installed_lib" ] \
    || fail "the consumer does not load the installed libopencv_cacti"

# pkg-config.
PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig pkg-config --exists cacti || fail "pkg-config does not find cacti"
# shellcheck disable=SC2046
g++ -std=c++17 -o "$work/consumer-pc" "$src/test/install_consumer/consumer.cpp" \
    $(PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig pkg-config --cflags --libs cacti) -Wl,-rpath,"$prefix/$libdir" \
    || fail "a build with pkg-config --cflags --libs cacti failed"
"$work/consumer-pc" || fail "the consumer built with pkg-config failed"

# An installed sample finds the installed library through its RPATH.
[ "$(loaded_cacti "$prefix/bin/cacti_reconstruct")" = "$installed_lib" ] \
    || fail "installed cacti_reconstruct does not load libopencv_cacti from the prefix: $(ldd "$prefix/bin/cacti_reconstruct" | grep cacti)"
"$prefix/bin/cacti_demo" --size 48 -T 4 --out "$work/demo" >"$work/demo.log" 2>&1 \
    || { cat "$work/demo.log" >&2; fail "installed cacti_demo"; }
grep -q "PSNR" "$work/demo.log" || fail "installed cacti_demo printed no PSNR"

# The installed plugin, from the prefix alone.
inspect=$(GST_PLUGIN_SYSTEM_PATH_1_0= GST_PLUGIN_PATH_1_0=$(dirname "$plugin") GST_REGISTRY_1_0=$work/registry.bin \
          GST_REGISTRY_FORK=no gst-inspect-1.0 cacti 2>&1) || { echo "$inspect" >&2; fail "gst-inspect-1.0 cacti"; }
grep -q "Filename *$plugin" <<<"$inspect" || { echo "$inspect" >&2; fail "the plugin was not loaded from $plugin"; }
for element in cactienc cactidec cactisrc cacticamera; do
    grep -q "^  $element:" <<<"$inspect" || { echo "$inspect" >&2; fail "no $element in the installed plugin"; }
done

# The Debian package.
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb") >"$work/cpack.log" 2>&1 \
    || { cat "$work/cpack.log" >&2; fail "cpack -G DEB"; }
deb=$(find "$work/deb" -maxdepth 1 -name '*.deb' | head -1)
[ -n "$deb" ] || fail "cpack wrote no .deb"
depends=$(dpkg-deb -f "$deb" Depends)
for package in libopencv-core libopencv-imgproc libgstreamer1.0-0 libgstreamer-plugins-base1.0-0 libaravis-0.8-0 \
               libgpiod2 libmatio11 libopencv-videoio libopencv-contrib; do
    grep -q "$package" <<<"$depends" || fail ".deb Depends lacks $package: $depends"
done
dpkg-deb -c "$deb" >"$work/deb-contents"
grep -q "gstreamer-1.0/libgstcacti.so" "$work/deb-contents" || fail "the .deb has no plugin"
echo "installed to $prefix: find_package and pkg-config consumers ran, cacti_demo ran, the plugin loaded; $(basename "$deb"): Depends $depends"
