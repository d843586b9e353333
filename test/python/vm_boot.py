"""Boots the CAN test VM (scripts/vm/build_image.sh's kernel and base initramfs) with a staged
scenario directory appended to the initramfs, and hands back what the scenario wrote to /out
(a tar.gz over the serial console). Used by test_can_vm.py and scripts/soak.py."""
import base64
import io
import pathlib
import re
import shutil
import subprocess
import tarfile


class VmError(RuntimeError):
    pass


def boot(vm_dir, stage, out, timeout):
    """stage: a directory holding scenario/run.sh (and its files); out: where /out goes.
    Returns the serial console text. Raises VmError when the VM did not boot or report."""
    vm_dir, stage, out = pathlib.Path(vm_dir), pathlib.Path(stage), pathlib.Path(out)
    scenario_cpio = subprocess.run("find . | cpio -o -H newc --quiet", shell=True, cwd=stage, capture_output=True,
                                   check=True).stdout
    initrd = stage.parent / (stage.name + ".cpio")
    initrd.write_bytes((vm_dir / "base.cpio").read_bytes() + scenario_cpio)
    cmd = ["qemu-system-x86_64", "-accel", "tcg", "-cpu", "qemu64", "-smp", "2", "-m", "1024",
           "-kernel", str(vm_dir / "vmlinuz"), "-initrd", str(initrd),
           "-append", "console=ttyS0 quiet panic=-1", "-nographic", "-no-reboot", "-monitor", "none",
           "-serial", "stdio"]
    try:
        p = subprocess.run(cmd, capture_output=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        raise VmError(f"the CAN VM did not finish within {timeout} s") from e
    serial = p.stdout.decode(errors="replace").replace("\r", "")
    if "VM-READY" not in serial:
        raise VmError(f"the VM did not boot (qemu exit {p.returncode}): {p.stderr.decode(errors='replace')[-400:]}"
                      f"{serial[-400:]}")
    m = re.search(r"VM-RESULTS-BEGIN\n(.*?)VM-RESULTS-END", serial, re.S)
    if not m:
        raise VmError(f"no results on the serial console:\n{serial[-2000:]}")
    shutil.rmtree(out, ignore_errors=True)
    with tarfile.open(fileobj=io.BytesIO(base64.b64decode(m.group(1))), mode="r:gz") as tar:
        tar.extractall(out)
    return serial
