#!/usr/bin/env bash
# The relocatable bundle: dist/vggt-edge-<version>-linux-x86_64/ (and the same as a .tar.gz), a
# folder that runs on any x86-64 Linux with glibc >= the build machine's (Debian 12: 2.36) and a
# Vulkan driver, with nothing of ours installed and no Vulkan loader:
#
#   bin/        vggt-edge, make_random_checkpoint, test_ops, test_model_forward (stripped,
#               RUNPATH $ORIGIN/../lib)
#   lib/        every shared library they and the validation layer need except glibc's, under its
#               SONAME (no symlinks: the device tool does not carry them), RUNPATH $ORIGIN; the
#               Vulkan loader libvulkan.so.1 among them, and the Khronos validation layer gzipped
#               (libVkLayer_khronos_validation.so.gz: 21 MiB -> 6.5 MiB; env.sh unpacks it once
#               per machine, see there)
#   share/vulkan/VkLayer_khronos_validation.json.in   the layer's manifest, its library_path
#               @LIBRARY_PATH@ (env.sh writes the path it unpacked the layer to)
#   share/vggt-edge/tests/data/      the fixtures the test binaries read (tests/support/test_data.h
#                                    finds them there)
#   env.sh      source it: VK_LAYER_PATH, and a Vulkan driver found on the machine (VK_ICD_FILENAMES)
#   gpu-check.sh   the device check (tools/bundle/gpu-check.sh)
#   MANIFEST.txt   revision, what each file is, the Debian package and version each library came from
#   licenses/   the copyright file of every package a library came from, OpenCV's licence
#
# The binaries are built in build-bundle/, linked against a minimal static OpenCV
# (tools/bundle/opencv_min.sh, tools/bundle/static_opencv.cmake): Debian's OpenCV needs ~240
# libraries (GDAL, FFmpeg, GStreamer, ICU, ...), far over the size limit.
#   tools/bundle/make_bundle.sh        (tools/dev bundle) prints the folder, its size and the tarball's
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${VGGT_EDGE_BUNDLE_BUILD_DIR:-$root/build-bundle}"
jobs="${VGGT_EDGE_JOBS:-$(nproc)}"
# The carried tarball must stay under the device tool's 64 MiB carry limit with room to spare.
max_tarball_mib=50
max_folder_mib=50  # what a GPU box or device is asked to hold
log() { printf '[bundle] %s\n' "$*" >&2; }

for tool in patchelf strip ldd; do
  command -v "$tool" >/dev/null || { log "needs $tool (Debian: apt-get install patchelf binutils)"; exit 1; }
done

ocv_prefix="$("$root/tools/bundle/opencv_min.sh")"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  # Compiled as build/ is (ccache reuses its objects), linked against the static OpenCV.
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
    -DCMAKE_PROJECT_vggt_edge_INCLUDE="$root/tools/bundle/static_opencv.cmake" -DVGGT_EDGE_STATIC_OPENCV="$ocv_prefix" \
    >/dev/null
fi
targets=(vggt-edge make_random_checkpoint test_ops test_model_forward)
nice -n 5 cmake --build "$build" --parallel "$jobs" --target "${targets[@]}"

version="$(sed -n 's/^project(vggt_edge VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")"
name="vggt-edge-$version-linux-$(uname -m)"
dist="$root/dist"
out="$dist/$name"
stage="$out.partial-$$"
rm -rf "$stage"
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,lib,licenses,share/vulkan,share/vggt-edge/tests/data}

cp "$build/vggt-edge" "$build/tools/make_random_checkpoint" "$build/tests/test_ops" "$build/tests/test_model_forward" \
  "$stage/bin/"
layer_src=/usr/lib/x86_64-linux-gnu/libVkLayer_khronos_validation.so
layer_json=/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json
[[ -f "$layer_src" && -f "$layer_json" ]] || { log "no validation layer here (apt-get install vulkan-validationlayers)"; exit 1; }
cp "$layer_src" "$stage/lib/"
# env.sh fills in where it unpacked the layer (an absolute path: the loader resolves a relative one
# from the manifest's folder, which is not the bundle's).
sed 's|"library_path": *"[^"]*"|"library_path": "@LIBRARY_PATH@"|' "$layer_json" \
  >"$stage/share/vulkan/VkLayer_khronos_validation.json.in"

# Every library ldd resolves for the programs and the layer, glibc's own excepted (the machine's
# glibc must be the one its dynamic loader belongs to).
glibc='^(linux-vdso|ld-linux|libc|libm|libmvec|libpthread|libdl|librt|libresolv|libutil|libanl)\.so'
declare -A packages=()
while read -r soname path; do
  [[ "$soname" =~ $glibc ]] && continue
  [[ -e "$stage/lib/$soname" ]] && continue
  cp -L "$path" "$stage/lib/$soname"
  real="$(readlink -f "$path")"
  # usrmerge: dpkg may know the file under /lib rather than /usr/lib.
  pkg="$({ dpkg -S "$real" || dpkg -S "${real#/usr}"; } 2>/dev/null | head -n 1 | cut -d: -f1 || true)"
  [[ -n "$pkg" ]] && packages[$pkg]=1
  printf 'lib/%s\t%s\t%s\n' "$soname" "$real" "${pkg:-?}" >>"$stage/.libs"
done < <(ldd "$stage"/bin/* "$stage/lib/libVkLayer_khronos_validation.so" |
           awk '$2 == "=>" && $3 ~ /^\// { print $1, $3 }' | sort -u)
if ldd "$stage"/bin/* | grep -q "not found"; then
  ldd "$stage"/bin/* | grep "not found" >&2
  log "a library the programs need is missing here"; exit 1
fi
packages[vulkan-validationlayers]=1

# The GCC runtime is kept aside, used only where the machine's is older than the programs need
# (env.sh decides): this one needs glibc 2.36 (Debian 12's), the rest of the bundle 2.34, and a
# machine's newer libstdc++ must win over ours (its Vulkan driver may need it).
mkdir -p "$stage/lib/gcc-runtime"
for l in libstdc++.so.6 libgcc_s.so.1; do
  if [[ -e "$stage/lib/$l" ]]; then mv "$stage/lib/$l" "$stage/lib/gcc-runtime/"; fi
done
strip "$stage"/bin/*
strip --strip-unneeded "$stage"/lib/*.so* "$stage"/lib/gcc-runtime/*.so*
patchelf --set-rpath '$ORIGIN/../lib' "$stage"/bin/*
for l in "$stage"/lib/*.so* "$stage"/lib/gcc-runtime/*.so*; do patchelf --set-rpath '$ORIGIN' "$l"; done
# The validation layer is the bundle's largest file and is only read by validated runs: stored
# gzipped (gzip is on every Linux), after ldd, strip and patchelf above have seen it.
gzip -9 -n "$stage/lib/libVkLayer_khronos_validation.so"
# The newest GCC runtime symbol versions the programs and libraries use: env.sh checks the
# machine's libstdc++ / libgcc_s for them.
objdump -T "$stage"/bin/* "$stage"/lib/*.so.[0-9]* "$layer_src" 2>/dev/null | grep -o 'GLIBCXX_[0-9.]*' | sort -uV | tail -n 1 \
  >"$stage/lib/gcc-runtime/needs-libstdc++"
objdump -T "$stage"/bin/* "$stage"/lib/*.so.[0-9]* "$layer_src" 2>/dev/null | grep -o 'GCC_[0-9.]*' | sort -uV | tail -n 1 \
  >"$stage/lib/gcc-runtime/needs-libgcc_s"

# The fixtures the two test binaries read (tests/model/tiny_a_fixture.h, test_forward_real_grid.cpp;
# test_storage_reads.cpp's device profile).
cp -r "$root/tests/data/golden" "$root/tests/data/device_profiles" "$stage/share/vggt-edge/tests/data/"

cp "$root/tools/bundle/gpu-check.sh" "$root/tools/bundle/env.sh" "$stage/"
chmod +x "$stage/gpu-check.sh"
for pkg in "${!packages[@]}"; do
  [[ -f "/usr/share/doc/$pkg/copyright" ]] && cp "/usr/share/doc/$pkg/copyright" "$stage/licenses/$pkg.copyright"
done
cp "$ocv_prefix/share/licenses/opencv4/LICENSE" "$stage/licenses/opencv-4.6.0.LICENSE"

{
  echo "vggt-edge $version bundle ($(uname -m)), revision $(git -C "$root" describe --always --dirty --abbrev=10 2>/dev/null || echo unknown)"
  echo "built $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(. /etc/os-release && echo "$PRETTY_NAME"), glibc $(ldd --version | head -n 1 | awk '{print $NF}')"
  echo "needs glibc >= $(objdump -T "$stage"/bin/* "$stage"/lib/*.so.[0-9]* "$layer_src" 2>/dev/null | grep -o 'GLIBC_[0-9.]*' | sort -uV | tail -n 1 | cut -d_ -f2)," \
    "and a libstdc++ with $(cat "$stage/lib/gcc-runtime/needs-libstdc++") or glibc >= $(objdump -T "$stage"/lib/gcc-runtime/*.so* | grep -o 'GLIBC_[0-9.]*' | sort -uV | tail -n 1 | cut -d_ -f2) for the bundled one (lib/gcc-runtime/)"
  echo "OpenCV: 4.6.0 static, core imgproc imgcodecs (PNG, JPEG, PXM, PFM) videoio (Motion-JPEG .avi only: no FFmpeg)"
  echo
  echo "library	from	Debian package"
  sort "$stage/.libs" | while IFS=$'\t' read -r lib from pkg; do
    [[ -e "$stage/lib/gcc-runtime/${lib#lib/}" ]] && lib="lib/gcc-runtime/${lib#lib/}"
    printf '%s\t%s\t%s %s\n' "$lib" "$from" "$pkg" "$(dpkg-query -W -f='${Version}' "$pkg" 2>/dev/null || true)"
  done
  printf 'lib/libVkLayer_khronos_validation.so.gz\t%s\tvulkan-validationlayers %s\n' "$layer_src" \
    "$(dpkg-query -W -f='${Version}' vulkan-validationlayers)"
} >"$stage/MANIFEST.txt"
rm "$stage/.libs"

rm -rf "$out" "$out.tar.gz"
mv -T "$stage" "$out"
trap - EXIT
tar -czf "$out.tar.gz.tmp-$$" -C "$dist" "$name" && mv "$out.tar.gz.tmp-$$" "$out.tar.gz"

mib() { awk -v b="$1" 'BEGIN { printf "%.1f MiB", b / 1048576 }'; }
dir_bytes="$(du -sb "$out" | cut -f1)"
tar_bytes="$(stat -c %s "$out.tar.gz")"
echo "$out: $(mib "$dir_bytes") ($(find "$out" -type f | wc -l) files)"
echo "  bin $(mib "$(du -sb "$out/bin" | cut -f1)"), lib $(mib "$(du -sb "$out/lib" | cut -f1)") (validation layer gzipped $(mib "$(stat -c %s "$out/lib/libVkLayer_khronos_validation.so.gz")")), fixtures $(mib "$(du -sb "$out/share/vggt-edge" | cut -f1)")"
echo "$out.tar.gz: $(mib "$tar_bytes")"
if ((dir_bytes > max_folder_mib * 1048576)); then
  log "the folder is over $max_folder_mib MiB"; exit 1
fi
if ((tar_bytes > max_tarball_mib * 1048576)); then
  log "the tarball is over $max_tarball_mib MiB"; exit 1
fi
