"""AMBER 3's physical parameters, in one place, and the URDF writer for `models/`.

Two parameter sets (see ../shared/reference/AMBER3.md):
  A: the AMBER 3 simulation model of Chao et al. 2016 (28.181 kg), for ZMP walking;
  B: the human-scale model of the same repository (79.776 kg), for push recovery.
Source of both: the public repository KennethChao/Amber3_FlatFeet
(`dynamics_embedding/body_struct.yaml`, `basic_Amber_3.0_v02.nb`, `basic_spring_Case8_1.nb`).

The URDF files in models/ are written by `python -m drake_biped.model_params` from these tables
(a test checks that the committed files match), so every number carries its source once.

Conventions: frame x forward, z up, the robot moves in the x-z plane. Every revolute joint and the
planar floating base turn about -y, so all angles share one sense: positive swings a leg
forward (hip flexion), negative bends the knee, and the planar angle of a link is the sum of the
angles from the base to it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"


@dataclasses.dataclass(frozen=True)
class Link:
    mass: float  # [kg]
    com: tuple[float, float]  # (x, z) of the COM in the link frame (at the proximal joint) [m]
    inertia: tuple[float, float, float]  # (Ixx, Iyy, Izz) about the COM [kg m^2]
    source: str  # where the numbers come from


@dataclasses.dataclass(frozen=True)
class AmberParams:
    name: str
    torso: Link
    thigh: Link
    shin: Link
    foot: Link
    thigh_length: float  # hip to knee [m]
    shin_length: float  # knee to ankle [m]
    torso_length: float  # hip to top of the torso, visual only [m]
    toe: float  # sole point in front of the ankle [m]
    heel: float  # sole point behind the ankle [m]
    ankle_height: float  # ankle above the sole [m]
    torque_limit: float  # [N m]
    hip_spread: float  # lateral offset of each hip, visual only (the model is planar) [m]
    source: str

    @property
    def total_mass(self) -> float:
        return self.torso.mass + 2 * (self.thigh.mass + self.shin.mass + self.foot.mass)


_REPO = "KennethChao/Amber3_FlatFeet"

# Set A. Full 3x3 tensors in the source (g mm^2); the model keeps their diagonals (the planar
# joint absorbs every out-of-plane effect, and the products of inertia are small).
AMBER3 = AmberParams(
    name="amber3",
    torso=Link(
        mass=10.41876,
        com=(0.0, 0.2511),
        inertia=(0.18857634534, 0.147542602, 0.05948365762),
        source=f"{_REPO} body_struct.yaml: mass, COM 0.2511 m above the hip, tensor diagonal",
    ),
    thigh=Link(
        mass=3.86506,
        com=(0.0, -0.18672),
        inertia=(0.02903243882, 0.02842522381, 0.00319955509),
        source=f"{_REPO} body_struct.yaml: COM 0.18672 m below the hip; tensor shared with shin",
    ),
    shin=Link(
        mass=3.86506,
        com=(0.0, -(0.4064 - 0.21968)),
        inertia=(0.02903243882, 0.02842522381, 0.00319955509),
        source=f"{_REPO} body_struct.yaml: COM 0.21968 m above the ankle",
    ),
    foot=Link(
        mass=1.151,
        com=(0.038, -0.0508 + 0.0069),
        inertia=(0.00154103764, 0.0089826712, 0.0084980635),
        source=f"{_REPO} body_struct.yaml: mass, tensor; COM uncertain (about 0.038 m in front "
        "of the ankle, 0.0069 m above the sole)",
    ),
    thigh_length=0.4064,
    shin_length=0.4064,
    torso_length=0.55,
    toe=0.1524,
    heel=0.0508,
    ankle_height=0.0508,
    torque_limit=71.5,
    hip_spread=0.09,
    source=f"{_REPO} basic_Amber_3.0_v02.nb, body_struct.yaml (set A of AMBER3.md)",
)

# Set B. Only I_yy is in the source; I_xx = I_yy and I_zz = 0.3 I_yy are placeholders for a
# slender link (they have no effect on the planar dynamics). The COM pairs (x, d) are read as
# x forward and d above the distal joint, which puts each COM nearer the proximal joint as in
# humans (uncertain).
AMBER3_HUMAN = AmberParams(
    name="amber3_human",
    torso=Link(
        mass=51.38,
        com=(0.0, 0.24),
        inertia=(0.41198, 0.41198, 0.3 * 0.41198),
        source=f"{_REPO} basic_spring_Case8_1.nb: mass, COM 0.24 m above the hip, I_yy",
    ),
    thigh=Link(
        mass=8.90135,
        com=(-0.0063, -(0.42 - 0.26826)),
        inertia=(0.2670, 0.2670, 0.3 * 0.2670),
        source=f"{_REPO} basic_spring_Case8_1.nb: mass, COM (-0.0063, 0.26826 above the knee)",
    ),
    shin=Link(
        mass=4.22757,
        com=(0.00145, -(0.42 - 0.23752)),
        inertia=(0.04662, 0.04662, 0.3 * 0.04662),
        source=f"{_REPO} basic_spring_Case8_1.nb: mass, COM (0.00145, 0.23752 above the ankle)",
    ),
    foot=Link(
        mass=1.06914,
        com=(0.02953, -0.05 + 0.01076),
        inertia=(0.007644, 0.007644, 0.007644),
        source=f"{_REPO} basic_spring_Case8_1.nb: mass, COM (0.02953, 0.01076 above the sole)",
    ),
    thigh_length=0.42,
    shin_length=0.42,
    torso_length=0.62,
    toe=0.2,
    heel=0.1,
    ankle_height=0.05,
    torque_limit=300.0,
    hip_spread=0.11,
    source=f"{_REPO} basic_spring_Case8_1.nb (set B of AMBER3.md); torque limit not in the "
    "source: 300 N m chosen for a 80 kg human-scale model",
)

PARAMETER_SETS = {p.name: p for p in (AMBER3, AMBER3_HUMAN)}

LEGS = ("left", "right")
JOINTS = ("hip", "knee", "ankle")
# Knee: straight (0) to fully bent; hip and ankle: a generous range of motion [rad].
JOINT_LIMITS = {"hip": (-1.6, 1.6), "knee": (-2.4, 0.0), "ankle": (-1.0, 1.0)}
JOINT_VELOCITY_LIMIT = 20.0  # [rad/s], generous; not enforced by the discrete plant
SOLE_SPHERE_RADIUS = 0.005  # [m] heel and toe contact spheres (point contact, DRAKE_NOTES)
FRICTION = 1.0  # static = dynamic friction of the soles; the ground has the same


def _inertial(link: Link, indent: str) -> str:
    ixx, iyy, izz = link.inertia
    x, z = link.com
    return (
        f"{indent}<!-- {link.source} -->\n"
        f"{indent}<inertial>\n"
        f'{indent}  <origin xyz="{x:g} 0 {z:g}"/>\n'
        f'{indent}  <mass value="{link.mass:g}"/>\n'
        f'{indent}  <inertia ixx="{ixx:g}" ixy="0" ixz="0" iyy="{iyy:g}" iyz="0" izz="{izz:g}"/>\n'
        f"{indent}</inertial>\n"
    )


def _box_link(name: str, link: Link, length: float, width: float, color: str) -> str:
    """A link hanging down from its proximal joint by `length` (thigh, shin)."""
    box = (
        f'<origin xyz="0 0 {-length / 2:g}"/><geometry><box size="{width:g} {width:g} {length:g}"/>'
    )
    # Collision boxes are slimmer than the visuals and stop short of the joints: they exist to
    # report a fall (a contact on anything but the soles), not to touch in normal walking.
    cbox = (
        f'<origin xyz="0 0 {-length / 2:g}"/>'
        f'<geometry><box size="{width * 0.6:g} {width * 0.6:g} {length * 0.7:g}"/>'
    )
    return (
        f'  <link name="{name}">\n'
        + _inertial(link, "    ")
        + f'    <visual>{box}</geometry><material name="{color}"/></visual>\n'
        + f"    <collision>{cbox}</geometry></collision>\n"
        + "  </link>\n"
    )


def _foot_link(name: str, p: AmberParams) -> str:
    length = p.toe + p.heel
    center_x = (p.toe - p.heel) / 2
    h = p.ankle_height
    r = SOLE_SPHERE_RADIUS
    spheres = ""
    for label, x in (("heel", -p.heel), ("toe", p.toe)):
        spheres += (
            f'    <collision name="{label}">\n'
            f'      <origin xyz="{x:g} 0 {-h + r:g}"/>'
            f'<geometry><sphere radius="{r:g}"/></geometry>\n'
            "      <drake:proximity_properties>\n"
            f'        <drake:mu_static value="{FRICTION:g}"/>\n'
            f'        <drake:mu_dynamic value="{FRICTION:g}"/>\n'
            "      </drake:proximity_properties>\n"
            "    </collision>\n"
        )
    return (
        f'  <link name="{name}">\n'
        + _inertial(p.foot, "    ")
        + f'    <visual><origin xyz="{center_x:g} 0 {-h / 2:g}"/>'
        f'<geometry><box size="{length:g} 0.08 {h:g}"/></geometry>'
        '<material name="foot"/></visual>\n'
        + f"    <!-- sole: toe {p.toe:g} m ahead of, heel {p.heel:g} m behind, "
        f"ankle {h:g} m above -->\n" + spheres + "  </link>\n"
    )


def _revolute(name: str, parent: str, child: str, xyz: str, limit: tuple, effort: float) -> str:
    lo, hi = limit
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/><child link="{child}"/>\n'
        f'    <origin xyz="{xyz}"/><axis xyz="0 -1 0"/>\n'
        f'    <limit lower="{lo:g}" upper="{hi:g}" effort="{effort:g}" '
        f'velocity="{JOINT_VELOCITY_LIMIT:g}"/>\n'
        "  </joint>\n"
    )


def _transmission(joint: str) -> str:
    return (
        f'  <transmission name="{joint}_transmission" type="SimpleTransmission">\n'
        f'    <joint name="{joint}"/>\n'
        f'    <actuator name="{joint}_motor"/>\n'
        "  </transmission>\n"
    )


def make_urdf(p: AmberParams) -> str:
    """The URDF text of parameter set `p` (planar base, 6 actuated joints, heel/toe spheres)."""
    parts = [
        '<?xml version="1.0"?>\n',
        "<!-- Written by `python -m drake_biped.model_params`; "
        "edit the tables there, not here. -->\n",
        f"<!-- {p.source}. Total mass {p.total_mass:.3f} kg. -->\n",
        f'<robot name="{p.name}" xmlns:drake="http://drake.mit.edu">\n',
        '  <material name="torso"><color rgba="0.25 0.4 0.7 1"/></material>\n',
        '  <material name="left"><color rgba="0.85 0.45 0.2 1"/></material>\n',
        '  <material name="right"><color rgba="0.55 0.55 0.6 1"/></material>\n',
        '  <material name="foot"><color rgba="0.2 0.2 0.2 1"/></material>\n',
        '  <link name="torso">\n',
        "    <!-- the torso frame is at the hip joint -->\n",
        _inertial(p.torso, "    "),
        f'    <visual><origin xyz="0 0 {p.torso_length / 2:g}"/>'
        f'<geometry><box size="0.12 {2 * p.hip_spread + 0.05:g} {p.torso_length:g}"/></geometry>'
        '<material name="torso"/></visual>\n',
        f'    <collision><origin xyz="0 0 {p.torso_length / 2 + 0.05:g}"/>'
        f'<geometry><box size="0.1 0.1 {p.torso_length - 0.1:g}"/></geometry></collision>\n',
        "  </link>\n",
        "  <!-- The floating base in the sagittal plane: coordinates (x, z, pitch); the axis is\n"
        "       the plane normal, -y so that pitch turns like every other joint. -->\n",
        '  <joint name="base" type="planar">\n'
        '    <parent link="world"/><child link="torso"/><axis xyz="0 -1 0"/>\n'
        "  </joint>\n",
    ]
    for side in LEGS:
        y = p.hip_spread if side == "left" else -p.hip_spread
        parts += [
            _box_link(f"{side}_thigh", p.thigh, p.thigh_length, 0.06, side),
            _box_link(f"{side}_shin", p.shin, p.shin_length, 0.05, side),
            _foot_link(f"{side}_foot", p),
            _revolute(
                f"{side}_hip",
                "torso",
                f"{side}_thigh",
                f"0 {y:g} 0",
                JOINT_LIMITS["hip"],
                p.torque_limit,
            ),
            _revolute(
                f"{side}_knee",
                f"{side}_thigh",
                f"{side}_shin",
                f"0 0 {-p.thigh_length:g}",
                JOINT_LIMITS["knee"],
                p.torque_limit,
            ),
            _revolute(
                f"{side}_ankle",
                f"{side}_shin",
                f"{side}_foot",
                f"0 0 {-p.shin_length:g}",
                JOINT_LIMITS["ankle"],
                p.torque_limit,
            ),
        ]
    parts += [_transmission(f"{side}_{j}") for side in LEGS for j in JOINTS]
    # The sole frame of each foot: on the sole, below the ankle; the controller's contact point.
    parts += [
        f'  <frame name="{side}_sole" link="{side}_foot" '
        f'xyz="0 0 {-p.ankle_height:g}" rpy="0 0 0"/>\n'
        for side in LEGS
    ]
    # The robot never collides with itself: only with the ground.
    members = "".join(
        f'    <drake:member link="{link}"/>\n'
        for link in ["torso"] + [f"{s}_{b}" for s in LEGS for b in ("thigh", "shin", "foot")]
    )
    parts.append(
        '  <drake:collision_filter_group name="robot">\n'
        + members
        + '    <drake:ignored_collision_filter_group name="robot"/>\n'
        "  </drake:collision_filter_group>\n"
    )
    parts.append("</robot>\n")
    return "".join(parts)


def write_models(directory: Path = MODELS_DIR) -> list[Path]:
    paths = []
    for p in PARAMETER_SETS.values():
        path = directory / f"{p.name}.urdf"
        path.write_text(make_urdf(p))
        paths.append(path)
    return paths


if __name__ == "__main__":
    for path in write_models():
        print(f"wrote {path}")


def parameter_table_markdown() -> str:
    """The README's parameter table (a test checks that the README holds this exact text)."""
    lines = [
        "| set | link | mass [kg] | COM (x, z) in link frame [m] "
        "| I_xx, I_yy, I_zz [kg m^2] | source |",
        "|---|---|---|---|---|---|",
    ]
    for p in PARAMETER_SETS.values():
        for label in ("torso", "thigh", "shin", "foot"):
            link: Link = getattr(p, label)
            inertia = ", ".join(f"{i:.6g}" for i in link.inertia)
            lines.append(
                f"| {p.name} | {label} | {link.mass:g} | ({link.com[0]:g}, {link.com[1]:g}) | "
                f"{inertia} | {link.source} |"
            )
        lines.append(
            f"| {p.name} | geometry | total {p.total_mass:.3f} | thigh {p.thigh_length:g}, "
            f"shin {p.shin_length:g}, toe {p.toe:g}, heel {p.heel:g}, ankle height "
            f"{p.ankle_height:g} | torque limit {p.torque_limit:g} N m | {p.source} |"
        )
    return "\n".join(lines)
