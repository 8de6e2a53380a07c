#!/usr/bin/env python3
"""Does MuJoCo accept a URDF's inertial data? One line per file:

    OK <file>: <n> bodies
    REFUSED <file>: <MuJoCo's error message>

exit status 1 if any file is refused (2 if one cannot be read or parsed as XML:
`ERROR <file>: ...`). MuJoCo's compiler warnings go to stderr, `warning <file>: ...`.

    pip install mujoco
    python3 tools/mujoco_check.py ROBOT.urdf [more.urdf ...]

The check is about the inertial data, not the geometry: every `<visual>` and
`<collision>` element is removed before the URDF reaches MuJoCo (their meshes,
`package://...` or relative .stl/.dae, would otherwise have to be found and decoded),
and so is any `<mujoco>` extension element the file carries, so that nothing in the
file can turn on `balanceinertia`, `inertiafromgeom="true"`, `boundmass` or
`boundinertia`. No compiler option is added: MuJoCo's URDF defaults (balanceinertia
false, boundmass = boundinertia = 0, no geoms left to infer an inertia from) keep a
non-physical body refused. `<n>` is MuJoCo's `nbody - 1`: the bodies after it fused
the links of fixed joints into their parents (`fusestatic`, its URDF default), the
world body not counted.

What MuJoCo refuses (read in google-deepmind/mujoco's src/user/user_util.cc
`mjuu_fullInertia`, user_objects.cc `mjCBody::Compile`, user_model.cc
`CheckBodyMassInertia`; thresholds confirmed on the 4.1.0 wheel), checked per link
before fixed links are fused:

  - "error 'inertia must have positive eigenvalues' in fullinertia": the smallest
    eigenvalue of the link's 3x3 inertia (about its CoM, as the URDF gives it) is
    below mjEPS = 1e-14, an ABSOLUTE bound in kg m^2 (1e-14 passes, the next double
    below it is refused; a rod 0.1, 0.1, 1e-16 is refused, and so would be a real
    but tiny part);
  - "inertia must satisfy A + B >= C; use 'balanceinertia' to fix": for the
    eigenvalues, `A + B < C` for some permutation, a strict floating-point comparison
    without tolerance: (A + B) / C = 1 exactly passes, 1 - 2.2e-16 is refused;
  - after fusing, "mass and inertia of moving bodies must be larger than mjMINVAL":
    a body with a joint whose mass or a principal moment is below mjMINVAL = 1e-15
    (1e-15 kg passes, 9e-16 is refused), unless a fixed child has them: a massless
    moving link, a moving link without `<inertial>` or with all six entries 0 (MuJoCo
    reads those as "no inertia given", not as an error).

Not caught: a link whose six inertia entries are 0 is accepted when it is fixed (a
point mass); a negative mass in a URDF is read as 0 by MuJoCo 4.1.0 (refused if the
link moves, silently massless if it is fixed). Line numbers in MuJoCo's messages
refer to the filtered copy, not to the file: use the element name.
"""
import sys
import xml.etree.ElementTree as ET

try:
    import mujoco
except ImportError as e:  # pragma: no cover
    sys.exit(f"mujoco_check: cannot import mujoco ({e}); pip install mujoco")


def filtered_urdf(path):
    """The URDF's text without `<visual>`, `<collision>` and `<mujoco>` elements."""
    root = ET.parse(path).getroot()
    if root.tag != "robot":
        raise ValueError(f"root element is <{root.tag}>, not <robot>")
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ("visual", "collision") or (
                parent is root and child.tag == "mujoco"
            ):
                parent.remove(child)
    return ET.tostring(root, encoding="unicode")


def check(path):
    """("OK", n bodies) or ("REFUSED", MuJoCo's message), and MuJoCo's warnings."""
    text = filtered_urdf(path)
    warnings = []
    mujoco.set_mju_user_warning(warnings.append)
    try:
        model = mujoco.MjModel.from_xml_string(text)
    except ValueError as e:
        msg = "; ".join(l.strip() for l in str(e).splitlines() if l.strip())
        return "REFUSED", msg, warnings
    finally:
        mujoco.set_mju_user_warning(None)
    return "OK", model.nbody - 1, warnings


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    status = 0
    for path in argv:
        try:
            verdict, what, warnings = check(path)
        except (OSError, ET.ParseError, ValueError) as e:
            print(f"ERROR {path}: {e}")
            status = max(status, 2)
            continue
        for w in warnings:
            print(f"warning {path}: {w.strip()}", file=sys.stderr)
        if verdict == "OK":
            print(f"OK {path}: {what} bodies")
        else:
            print(f"REFUSED {path}: {what}")
            status = max(status, 1)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
