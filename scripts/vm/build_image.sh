#!/usr/bin/env bash
# Builds the CAN test VM's kernel and base initramfs (test/vm/test_can_vm.py boots them):
# Debian's linux-image-amd64 kernel, downloaded as a .deb and unpacked here (never installed on
# the host), its CAN modules (can, can-raw, can-dev, vcan; sch_tbf for back-pressure), static
# busybox, iproute2's ip and tc, can-utils, and the valvetrain binary with every shared library
# ldd names. The scenario goes in a second cpio archive the kernel unpacks over this one.
#
# usage: scripts/vm/build_image.sh OUTDIR VALVETRAIN_BIN ENGINE_YAML
set -euo pipefail
out=$1 bin=$2 config=$3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out/cache"
kpkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-/ {print $2; exit}')
[ -n "$kpkg" ] || { echo "build_image: apt knows no linux-image-amd64 (run apt-get update)" >&2; exit 1; }
deb=$(ls "$out"/cache/"$kpkg"_*.deb 2>/dev/null | head -1 || true)
if [ -z "$deb" ]; then
  (cd "$out/cache" && apt-get download "$kpkg" >/dev/null 2>&1) || {
    echo "build_image: cannot download $kpkg" >&2; exit 1; }
  deb=$(ls "$out"/cache/"$kpkg"_*.deb | head -1)
fi
kdir="$out/cache/kernel"
if [ ! -d "$kdir/boot" ]; then
  rm -rf "$kdir.tmp" && dpkg-deb -x "$deb" "$kdir.tmp" && mv "$kdir.tmp" "$kdir"
fi
cp "$kdir"/boot/vmlinuz-* "$out/vmlinuz"
mods=$(ls -d "$kdir"/lib/modules/*/kernel)

root="$out/root"
rm -rf "$root"
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,usr/local/bin,usr/local/lib,modules,proc,sys,dev,tmp,out,scenario,etc}
cp /bin/busybox "$root/bin/busybox"
cp "$here/init" "$root/init"
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko net/sched/sch_tbf.ko; do
  cp "$mods/$m" "$root/modules/"
done
tools=(/usr/sbin/ip /usr/sbin/tc /usr/bin/candump /usr/bin/cansend /usr/bin/canplayer /usr/bin/cangen)
for t in "${tools[@]}"; do cp "$t" "$root/usr/local/bin/"; done
cp "$bin" "$root/usr/local/bin/valvetrain"
# Shared libraries by ldd (the ROS ones included); the loader where the binaries expect it.
for t in "${tools[@]}" "$bin"; do
  ldd "$t" | awk '/=> \// {print $3} /^\t\/lib/ {print $1}'
done | sort -u | while read -r lib; do
  case "$lib" in
    /lib64/ld-linux-x86-64.so.2) mkdir -p "$root/lib64" && cp -L "$lib" "$root/lib64/" ;;
    *) cp -L "$lib" "$root/usr/local/lib/" ;;
  esac
done
cp "$config" "$root/etc/engine.yaml"
(cd "$root" && find . | cpio -o -H newc --quiet) >"$out/base.cpio"
echo "build_image: $out/vmlinuz ($kpkg), $out/base.cpio ($(du -h "$out/base.cpio" | cut -f1))"
