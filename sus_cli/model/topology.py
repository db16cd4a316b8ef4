"""Coordinates and frames: which bodies, floats and blade tips exist, and how elements attach.

Coordinates are laid out bodies first (vars), then floats and blade tips, then the support
(params). Each body and full blade tip gets a 6-DOF :class:`BodyFrame`; a float or a
massless blade tip is a :class:`FloatFrame` with some DOFs free in its parent's axes; an
element end is its frame, or an :class:`OffsetFrame` at a point on it.
"""

from __future__ import annotations

import numpy as np

from ..mechanics.jet import numbers, scalar
from ..mechanics.kinematics import BodyFrame, FloatFrame, Frame, OffsetFrame, rotation, root_frame
from . import schema
from .compiled import BodyInfo, Coordinate
from .mirroring import Copy
from .quantities import Quantities


class _Placeholder(Frame):
    """Stands in for the support frame until its coordinates exist (floats may sit on it)."""

    def __init__(self, name):
        self.name = name
        self.deps = ()


class PendulumTop(BodyFrame):
    """The frame of an inverted pendulum's top: slots ``own`` (horizontal and yaw, global
    indices) are its own, the others its base's (filled by :func:`_share` once they exist)."""

    def __init__(self, name: str, own: dict, base: str, anchor, position):
        super().__init__(name, [-1] * 6, offset=[0.0, 0.0, anchor[2]])
        self.own = own              # slot -> global coordinate index
        self.base = base            # the base's id
        self.anchor = anchor        # top − base at nominal, internal axes (m)
        self.position = position    # nominal position, model-frame axes (m)


class Topology:
    """The coordinate list, the frames by id, and the mirrored copies of blades and floats."""

    def __init__(self, q: Quantities, model: schema.ModelFile):
        self.q = q
        self.model = model
        self.convention = q.convention
        self.coordinates: list[Coordinate] = []
        self.nominal: list[float] = []
        self.frames: dict[str, Frame] = {}
        self.copies: dict[str, dict[str, Copy]] = {}  # section -> full name -> copy
        self.pendulum_tops: set[str] = set()          # bodies whose frame is an inverted pendulum's top

    # -- coordinates -------------------------------------------------------------------
    def add_coords(self, owner: str, kind: str, dofs, values) -> list[int]:
        out = []
        for dof, value in zip(dofs, values):
            out.append(len(self.coordinates))
            self.coordinates.append(Coordinate(f"{dof}{owner}", kind, owner, dof))
            self.nominal.append(scalar(value))   # a float (complex under a complex step)
        return out

    def nominal_of(self, frame: Frame) -> np.ndarray:
        """Nominal position of a body frame's origin, in model-frame axes."""
        if isinstance(frame, PendulumTop):
            return frame.position
        g0 = min(frame.index6)  # a body's coordinates are consecutive, in model order
        return np.array(self.nominal[g0:g0 + 3])

    def body_frame(self, owner: str, kind: str, position) -> BodyFrame:
        conv = self.convention
        idx = self.add_coords(owner, kind, conv.dofs, list(position) + [0.0, 0.0, 0.0])
        return BodyFrame(owner, [idx[m] for m in conv.perm])

    # -- bodies, floats, blade tips, support ------------------------------------------
    def bodies(self) -> list[BodyInfo]:
        q, out = self.q, []
        self.frames[self.model.support.id] = _Placeholder(self.model.support.id)
        tops = {}
        for k, ip in enumerate(self.model.inverted_pendulums):
            if ip.top in tops:
                raise q.error(("inverted_pendulums", k, "top"), f"body '{ip.top}' is the top of two inverted pendulums")
            tops[ip.top] = (ip.base, ("inverted_pendulums", k))
        for i, b in enumerate(self.model.bodies):
            path = ("bodies", i)
            if b.id in self.frames or b.id == self.model.support.id:
                raise q.error(path + ("id",), f"duplicate id '{b.id}'")
            mass = q.positive(b.mass, path + ("mass",), "mass")
            inertia = q.inertia(b.inertia, path + ("inertia",))
            position = q.vec(b.position, path + ("position",))
            if b.id in tops:
                frame = self.pendulum_top(b.id, position, *tops[b.id])
                self.pendulum_tops.add(b.id)
            else:
                frame = self.body_frame(b.id, "var", position)
            self.frames[b.id] = frame
            out.append(BodyInfo(b.id, b.label, mass, inertia, frame, q.shape(b.shape, path + ("shape",))))
        return out

    def pendulum_top(self, top: str, position, base: str, path) -> PendulumTop:
        """The top of an inverted pendulum (SUMCON's save$IP): its own horizontal position and yaw
        (vars, absolute like any body's), its base's height + the leg length, pitch and roll.

        A top on the support gets the support's coordinates in :meth:`support`.
        """
        q, conv = self.q, self.convention
        if base == self.model.support.id:
            base_position = q.vec(self.model.support.position, ("support", "position"))
        elif isinstance(self.frames.get(base), BodyFrame) and base not in self.pendulum_tops:
            base_position = self.nominal_of(self.frames[base])
        else:
            raise q.error(path + ("base",), f"the base '{base}' must be the support or a 6-DOF body declared "
                                            "before the top" + self.known_bodies())
        own = [d for d in conv.dofs if conv.slot(d) in (0, 1, 3)]   # horizontal translations and yaw
        idx = self.add_coords(top, "var", own, [position[conv.dofs.index(d)] if conv.slot(d) < 3 else 0.0
                                                for d in own])
        anchor = conv.axes @ (np.asarray(position) - base_position)
        frame = PendulumTop(top, {conv.slot(d): g for d, g in zip(own, idx)}, base, anchor,
                            numbers(position))
        if base != self.model.support.id:
            _share(frame, self.frames[base])
        return frame

    def floats(self, float_copies: list[Copy], blade_copies: list[Copy], blade_kind: dict) -> list[str]:
        """Float frames: declared floats and the tips of xtra-lite and lite blades."""
        q, conv = self.q, self.convention
        self.copies["blades"] = {c.name: c for c in blade_copies}
        self.copies["floats"] = {c.name: c for c in float_copies}
        specs = []  # (name, parent id, anchor, free DOF names, free slots, path)
        for c in float_copies:
            slots = []
            for k, dof in enumerate(c.item.free):
                slot = conv.slot(dof)
                if slot in slots:
                    raise q.error(c.path + ("free", k), f"DOF '{dof}' listed twice")
                slots.append(slot)
            specs.append((c.name, c.item.on, q.point(c.item.at, c.path + ("at",)), c.item.free, slots, c.path))
        for c in blade_copies:
            if blade_kind[c.name] != "full":  # full tips are 6-DOF bodies
                specs.append((c.name, c.item.on, q.point(c.item.tip, c.path + ("tip",)), [conv.vertical], [2],
                              c.path))
        names = []
        for name, parent, anchor, dofs, slots, path in specs:
            if name in self.frames:
                raise q.error(path, f"duplicate id '{name}' (bodies, floats and blades share one namespace)")
            parent_frame = self.frames.get(parent)
            if parent_frame is None:
                raise q.error(path + ("on",), f"unknown body '{parent}'" + self.known())
            # a float's DOFs are ordered as in the model frame's coordinate order
            order = sorted(range(len(slots)), key=lambda k: conv.dofs.index(dofs[k]))
            kind = "var" if blade_kind.get(name) == "lite" else "float"  # a lite tip has mass
            idx = self.add_coords(name, kind, [dofs[k] for k in order], [0.0] * len(slots))
            self.frames[name] = FloatFrame(name, parent_frame, anchor, {slots[k]: g for k, g in zip(order, idx)})
            names.append(name)
        return names

    def full_blade_tips(self, blade_copies: list[Copy], blade_kind: dict, bodies: list[BodyInfo]) -> list[str]:
        """'full' blade tips: 6-DOF rigid bodies at the tip; nominal = host's nominal pose + tip."""
        q, m = self.q, self.model
        names = []
        for c in blade_copies:
            if blade_kind[c.name] != "full":
                continue
            b = c.item
            if c.name in self.frames:
                raise q.error(c.path, f"duplicate id '{c.name}'")
            if b.on == m.support.id:
                host_pos = q.vec(m.support.position, ("support", "position"))
            else:
                host_pos = next((self.nominal_of(bb.frame) for bb in bodies if bb.id == b.on), None)
            if host_pos is None:
                raise q.error(c.path + ("on",), f"unknown body '{b.on}' (a full blade sits in a body or "
                                                "the support)" + self.known())
            tip = host_pos + self.convention.axes.T @ q.point(b.tip, c.path + ("tip",))
            self.frames[c.name] = self.body_frame(c.name, "var", tip)
            names.append(c.name)
        return names

    def support(self) -> BodyInfo:
        """The support's coordinates (params, last) and frame, put under the floats on it."""
        m, q = self.model, self.q
        frame = self.body_frame(m.support.id, "param", q.vec(m.support.position, ("support", "position")))
        placeholder = self.frames[m.support.id]
        self.frames[m.support.id] = frame
        for fr in self.frames.values():
            if isinstance(fr, PendulumTop) and fr.base == m.support.id:
                _share(fr, frame)
        for fr in self.frames.values():
            if isinstance(fr, FloatFrame):
                _replace_parent(fr, placeholder, frame)
                _refresh(fr)   # a float on an inverted pendulum's top: the top's coordinates are final now
        return BodyInfo(m.support.id, m.support.label, 0.0, np.zeros((3, 3)), frame,
                        q.shape(m.support.shape, ("support", "shape")))

    # -- element ends ------------------------------------------------------------------
    def end_frame(self, end: schema.End, c: Copy, which: str, allow_angles=False) -> Frame:
        q, path = self.q, c.path + (which,)
        target = end.target
        if end.kind in ("blade", "float"):
            section = "blades" if end.kind == "blade" else "floats"
            target = self.resolve_copy(section, target, c, path + (end.kind,))
        elif target not in self.frames or isinstance(self.frames[target], FloatFrame):
            raise q.error(path + ("body",), f"unknown body '{target}'" + self.known_bodies())
        base = self.frames[target]
        at = q.point(end.at, path + ("at",))
        rot = None
        if end.angles is not None:
            if not allow_angles:
                raise q.error(path + ("angles",), "angles are only meaningful for springs and dampers")
            rot = rotation(q.vec(end.angles, path + ("angles",)), self.convention.order)  # yaw, pitch, roll
        if not at.any() and rot is None:
            return base
        return OffsetFrame(f"{target}@{list(at)}", base, at, rot)

    def resolve_copy(self, section: str, ref: str, c: Copy, path) -> str:
        """The copy of a mirrored blade or float that element copy ``c`` attaches to."""
        table = self.copies[section]
        if ref in table:
            return ref
        matches = [k for k, v in table.items() if v.base == ref]
        if not matches:
            known = ", ".join(sorted({v.base for v in table.values()})) or "none"
            raise self.q.error(path, f"unknown {section[:-1]} '{ref}' ({section}: {known})")
        if len(matches) == 1:
            return matches[0]
        want = {}
        for axis in table[matches[0]].signs:
            if axis not in c.signs:
                raise self.q.error(path, f"'{ref}' is mirrored in {axis} but this element is not: "
                                         f"name one copy ({', '.join(matches)})")
            want[axis] = c.signs[axis]
        for k in matches:
            if table[k].signs == want:
                return k
        raise self.q.error(path, f"no copy of '{ref}' matches")  # pragma: no cover

    def body(self, body_id: str, path) -> BodyFrame:
        frame = self.frames.get(body_id)
        if not isinstance(frame, BodyFrame):
            raise self.q.error(path, f"unknown body '{body_id}'" + self.known_bodies())
        return frame

    def known_bodies(self) -> str:
        names = [k for k, f in self.frames.items() if isinstance(f, BodyFrame)]
        return f" (bodies: {', '.join(names)})"

    def known(self) -> str:
        names = list(self.frames)
        return f" (known: {', '.join(names)})" if names else ""


def _share(top: PendulumTop, base: BodyFrame):
    """Give an inverted pendulum's top its own slots and the base's vertical, pitch and roll."""
    top.index6 = tuple(top.own.get(slot, base.index6[slot]) for slot in range(6))
    top.deps = tuple(dict.fromkeys(top.index6))


def _refresh(frame: FloatFrame):
    if isinstance(frame.parent, FloatFrame):
        _refresh(frame.parent)
    frame.deps = tuple(frame.parent.deps) + tuple(frame.free.values())


def _replace_parent(frame: FloatFrame, old, new):
    if frame.parent is old:
        frame.parent = new
        frame.deps = tuple(new.deps) + tuple(frame.free.values())
    elif isinstance(frame.parent, FloatFrame):
        _replace_parent(frame.parent, old, new)
        frame.deps = tuple(frame.parent.deps) + tuple(frame.free.values())


def unsupported_bodies(terms, bodies: list[BodyInfo], support_id: str) -> list[str]:
    """Bodies with no elastic path (wire or spring) to the support."""
    parent: dict = {}

    def find(a):
        parent.setdefault(a, a)
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for term in terms:
        owners = [root_frame(f).name for f in term.owners()]
        for a, b in zip(owners, owners[1:]):
            parent[find(a)] = find(b)
    root = find(support_id)
    return [b.id for b in bodies if find(b.id) != root]
