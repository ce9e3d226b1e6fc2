"""meshcat replay of a crossing run: a self-contained HTML animation (no server) or the live viewer.

Every call into ``meshcat`` of the project lives in this module (and the 127.0.0.1 server wrapper
:mod:`viz._meshcat_server`). The scene (:class:`viz.scene.Scene`) is drawn
in the track frame of ``docs/conventions.md`` (x along the track, y towards the frog side, z up):

- ``/frog/<part>``: the rail parts (stock, check, wing, nose) as meshes from the interpolated sections;
- ``/vehicle/wheelset_<i>``, ``/vehicle/bogie_<k>``, ``/vehicle/car_body``: wheelsets as meshes, bogie frames as
  boxes and the car body as a wireframe box, animated;
- ``/contacts/wheelset_<i>/<candidate>``: a sphere per contact point, coloured by the rail part carrying it and
  shown while it carries load;
- ``/forces/wheelset_<i>/<candidate>`` (optional): an arrow per contact, 0.4 m for a force equal to the static
  wheel load, pointing along the force the rail exerts on the wheel.

The animation plays ``slowdown`` times slower than real time; its time scrubber (meshcat's "Animations" panel)
shows playback seconds = simulation time x ``slowdown``. Keyframes are dense (every ``dense_dt`` of simulation time)
while a wheelset is on the crossing and sparse elsewhere (three.js interpolates linearly between them).

:func:`replay_html` builds the page **in process**: a stand-in for meshcat's ``ViewerWindow`` keeps the scene tree
exactly as ``meshcat-server`` does, so ``Visualizer.static_html()`` returns the same self-contained page (three.js
and the scene inlined) without starting a server or opening a port. :func:`serve` opens the live viewer (meshcat's
server, bound to 127.0.0.1 only) with the same scene.
"""

from __future__ import annotations

import html as _html
import os
from pathlib import Path

import numpy as np
import umsgpack

import meshcat
import meshcat.geometry as g
from meshcat.animation import Animation, AnimationClip, AnimationTrack
from meshcat.commands import SetAnimation

from .events import CANDIDATE_NAMES
from .meshes import PART_COLORS, TriMesh
from .scene import CONTACT_PART, Scene

__all__ = ["build_visualizer", "replay_html", "write_html", "serve", "SLOWDOWN"]

SLOWDOWN = 25.0
"""Default playback slowdown (playback seconds per simulated second). [-]"""
FORCE_ARROW_SCALE = 0.4
"""Arrow length for a force equal to the static wheel load. [m]"""
CONTACT_RADIUS = 0.02
"""Radius of the contact-point spheres. [m]"""


def _hex(rgb) -> int:
    r, gg, b = (int(v) for v in rgb[:3])
    return (r << 16) | (gg << 8) | b


class _MeshWithNormals(g.TriangularMeshGeometry):
    """meshcat's TriangularMeshGeometry plus vertex normals (so three.js does not recompute them)."""

    __slots__ = ["normals"]

    def __init__(self, mesh: TriMesh):
        super().__init__(mesh.vertices, mesh.triangles)
        self.normals = np.asarray(mesh.normals, dtype=np.float32)

    def lower(self, object_data):
        d = super().lower(object_data)
        d["data"]["attributes"]["normal"] = g.pack_numpy_array(self.normals.T)
        return d


class _InProcessWindow:
    """Stand-in for ``meshcat.visualizer.ViewerWindow``: keeps the scene tree as ``meshcat-server`` does and
    renders ``static_html()`` from it, with no server process."""

    def __init__(self, title: str = "frogmbs replay", overlay: str = ""):
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()
        self.title = title
        self.overlay = overlay

    def send(self, command):
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        packed = umsgpack.packb(data)
        path = [p for p in data.get("path", "").split("/") if p]
        kind = data["type"]
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object = packed
            node.properties = []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        elif kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()

    def get_scene(self) -> str:
        from meshcat.servers.tree import walk
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

        cmds = []
        for node in walk(self.tree):
            if node.object is not None:
                cmds.append(create_command(node.object))
            for p in node.properties:
                cmds.append(create_command(p))
            if node.transform is not None:
                cmds.append(create_command(node.transform))
            if node.animation is not None:
                cmds.append(create_command(node.animation))
        js = Path(VIEWER_ROOT, "main.min.js").read_text()
        return _PAGE.format(title=_html.escape(self.title), mainminjs=js, commands="".join(cmds),
                            overlay=self.overlay)

    def open(self):  # the Visualizer API; nothing to open
        return self

    def close(self):
        pass


_PAGE = """<!DOCTYPE html>
<html>
  <head><meta charset=utf-8><title>{title}</title></head>
  <body>
    <div id="meshcat-pane"></div>
    <div id="frogmbs-info">{overlay}</div>
    <script>
{mainminjs}
    </script>
    <script>
      var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
      {commands}
    </script>
    <style>
      body {{ margin: 0; }}
      #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
      #frogmbs-info {{ position: absolute; left: 8px; bottom: 8px; padding: 6px 9px; font: 12px sans-serif;
                      color: #222; background: rgba(255,255,255,0.8); border-radius: 4px; max-width: 46vw; }}
      #frogmbs-info span {{ display: inline-block; width: 10px; height: 10px; margin: 0 3px 0 8px; }}
    </style>
  </body>
</html>
"""


def _overlay(scene: Scene, slowdown: float) -> str:
    parts = "".join(f'<span style="background:#{_hex(c):06x}"></span>{p}' for p, c in PART_COLORS.items())
    return (f"<b>{_html.escape(scene.label)}</b> &mdash; {_html.escape(str(scene.info.get('scenario', '')))}<br>"
            f"playback {slowdown:g}&times; slower than real time (scrubber: simulation time &times; {slowdown:g});"
            f" rail parts and their contact points:{parts}")


def _keys(scene: Scene, w: int | None, dense_dt: float, sparse_dt: float) -> np.ndarray:
    """Sample indices of the keyframes: every ``dense_dt`` while wheelset ``w`` (any wheelset if None) is on the
    crossing, every ``sparse_dt`` elsewhere, plus the first and last samples."""
    t = scene.t
    n = t.size
    if n == 0:
        return np.zeros(0, int)
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    z0, z1 = scene.frog_zone()
    xs = scene.x if w is None else scene.x[:, [w]]
    on = np.any((xs > z0 - 0.5) & (xs < z1 + 0.3), axis=1)
    dense = np.arange(0, n, max(1, int(round(dense_dt / dt))))
    sparse = np.arange(0, n, max(1, int(round(sparse_dt / dt))))
    return np.unique(np.concatenate([dense[on[dense]], sparse, [n - 1]]))


def _track(name: str, jstype: str, times: np.ndarray, values) -> AnimationTrack:
    return AnimationTrack(name, jstype, frames=[float(v) for v in times], values=values)


def _clip(tracks: list[AnimationTrack], fps: float) -> AnimationClip:
    return AnimationClip(tracks={tr.name: tr for tr in tracks}, fps=fps)


def _rot_z_to(v: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) rotating +z onto the directions of v (m, 3)."""
    n = np.linalg.norm(v, axis=1, keepdims=True)
    d = v / np.where(n > 0, n, 1.0)
    d[n[:, 0] == 0] = (0.0, 0.0, 1.0)
    # q = (z x d, 1 + z.d) normalised; opposite direction handled by a 180 degree turn about x
    q = np.stack([-d[:, 1], d[:, 0], np.zeros(len(d)), 1.0 + d[:, 2]], 1)
    opp = q[:, 3] < 1e-9
    q[opp] = (1.0, 0.0, 0.0, 0.0)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _arrow_mesh(color) -> TriMesh:
    """Unit arrow along +z from the origin: shaft radius 9 mm, head radius 24 mm (stretches with the arrow)."""
    from .meshes import _revolve

    prof_y = np.array([0.0, 0.0, 0.90, 0.90, 1.0])
    prof_r = np.array([0.0, 0.009, 0.009, 0.024, 0.0])
    v, f = _revolve(prof_y, prof_r, 12)
    v = v[:, [0, 2, 1]]  # revolve about y -> about z
    f = f[:, ::-1]
    return TriMesh.build(v, f, color, "arrow")


def build_visualizer(scene: Scene, vis=None, *, slowdown: float = SLOWDOWN, forces: bool = True,
                     dense_dt: float = 1e-3, sparse_dt: float = 5e-3, loop: bool = True,
                     at_time: float | None = None, wheel_opacity: float = 0.55):
    """Draw ``scene`` into a meshcat ``Visualizer`` (a new in-process one if ``vis`` is None) and set the
    animation; returns the Visualizer.

    Parameters
    ----------
    scene : Scene
        The run to show.
    vis : meshcat.Visualizer, optional
        Target (e.g. a live viewer).
    slowdown : float
        Playback seconds per simulated second. [-]
    forces : bool
        Draw the contact-force arrows.
    dense_dt, sparse_dt : float
        Keyframe spacing while a wheelset is on the crossing and elsewhere. [s]
    loop : bool
        Repeat the animation.
    at_time : float, optional
        Instead of an animation, show the state at this simulation time (the nearest sample). [s]
    wheel_opacity : float
        Opacity of the wheels, so that contact points and force arrows under them stay visible. [-]
    """
    if vis is None:
        vis = meshcat.Visualizer(window=_InProcessWindow(f"frogmbs replay: {scene.label}",
                                                         _overlay(scene, slowdown)))
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    for part, m in scene.parts.items():
        if m.vertices.size:
            vis["frog"][part].set_object(_MeshWithNormals(m), g.MeshLambertMaterial(color=_hex(m.color)))
    nws = scene.x.shape[1]
    wmesh = _MeshWithNormals(scene.wheelset)
    wmat = g.MeshLambertMaterial(color=_hex(scene.wheelset.color), opacity=float(wheel_opacity))
    fb = scene.frame_box.vertices
    cb = scene.car_body_box.vertices
    for w in range(nws):
        vis["vehicle"][f"wheelset_{w}"].set_object(wmesh, wmat)
    fmesh = _MeshWithNormals(scene.frame_box)
    for k in range(scene.frame_position.shape[1]):
        vis["vehicle"][f"bogie_{k}"].set_object(fmesh, g.MeshLambertMaterial(color=_hex(scene.frame_box.color),
                                                                             opacity=0.35))
    body = vis["vehicle"]["car_body"]
    body.set_object(g.Box([float(v) for v in cb.max(0) - cb.min(0)]),
                    g.MeshBasicMaterial(color=_hex(scene.car_body_box.color), wireframe=True, opacity=0.35))
    fps = 1.0 / slowdown  # key times in simulated seconds; three.js divides by fps
    anim = Animation(default_framerate=fps)
    if at_time is not None and scene.n:
        _pose_at(vis, scene, int(np.argmin(np.abs(scene.t - at_time))), forces)
    elif scene.n:
        body_off = 0.5 * (cb.max(0) + cb.min(0))
        kk = _keys(scene, None, sparse_dt, sparse_dt)
        tt = scene.t[kk]
        anim.clips[vis["vehicle"]["car_body"].path] = _clip([
            _track("position", "vector3", tt, (scene.car_body_position[kk] + body_off).tolist()),
            _track("quaternion", "quaternion", tt, scene.car_body_quaternion[kk].tolist())], fps)
        for k in range(scene.frame_position.shape[1]):
            anim.clips[vis["vehicle"][f"bogie_{k}"].path] = _clip([
                _track("position", "vector3", tt, scene.frame_position[kk, k].tolist()),
                _track("quaternion", "quaternion", tt, scene.frame_quaternion[kk, k].tolist())], fps)
        arrow = {p: _arrow_mesh(c) for p, c in PART_COLORS.items()}
        arrow_geo = {p: _MeshWithNormals(m) for p, m in arrow.items()}
        scale = FORCE_ARROW_SCALE / max(scene.static_wheel_load, 1.0)
        for w in range(nws):
            kk = _keys(scene, w, dense_dt, sparse_dt)
            tt = scene.t[kk]
            anim.clips[vis["vehicle"][f"wheelset_{w}"].path] = _clip([
                _track("position", "vector3", tt, scene.wheelset_position[kk, w].tolist()),
                _track("quaternion", "quaternion", tt, scene.wheelset_quaternion[kk, w].tolist())], fps)
            pos = scene.contact_position[:, w]
            for slot in range(pos.shape[1]):
                on_all = np.isfinite(pos[:, slot, 0])
                if not on_all.any():
                    continue
                part = CONTACT_PART[slot]
                name = CANDIDATE_NAMES[slot]
                # keys: the wheelset's, plus every contact start/end (so short contacts are not skipped)
                edges = np.nonzero(np.diff(on_all.astype(np.int8)) != 0)[0]
                ks = np.unique(np.concatenate([kk, edges, edges + 1]))
                ks = ks[ks < scene.n]
                on = on_all[ks]
                p = pos[ks, slot].copy()
                # keep the last known position while hidden (no jumps from NaN)
                idx = np.where(on, np.arange(ks.size), -1)
                np.maximum.accumulate(idx, out=idx)
                first = int(np.argmax(on))
                idx[idx < 0] = first
                p = p[idx]
                t_s = scene.t[ks]
                node = vis["contacts"][f"wheelset_{w}"][name]
                node.set_object(g.Sphere(CONTACT_RADIUS), g.MeshLambertMaterial(color=_hex(PART_COLORS[part])))
                anim.clips[node.path] = _clip([_track("position", "vector3", t_s, p.tolist()),
                                               _track("visible", "boolean", t_s, [bool(v) for v in on])], fps)
                if forces:
                    f = scene.contact_force[ks, w, slot][idx] * scale
                    length = np.maximum(np.linalg.norm(f, axis=1), 1e-4)
                    an = vis["forces"][f"wheelset_{w}"][name]
                    an.set_object(arrow_geo[part], g.MeshLambertMaterial(color=_hex(PART_COLORS[part])))
                    sc_ = np.stack([np.ones_like(length), np.ones_like(length), length], 1)
                    anim.clips[an.path] = _clip([
                        _track("position", "vector3", t_s, p.tolist()),
                        _track("quaternion", "quaternion", t_s, _rot_z_to(f).tolist()),
                        _track("scale", "vector3", t_s, sc_.tolist()),
                        _track("visible", "boolean", t_s, [bool(v) for v in on])], fps)
    # camera: orbit target on the nose, eye behind and above on the stock side (the "rotated" node is y-up)
    z0, z1 = scene.frog_zone()
    g2 = 0.5 * float(scene.info.get("gauge", 1.435))
    vis["/Cameras/default"].set_transform(_translation([0.3, 0.7 * g2, 0.05]))
    # the camera node is y-up: [a, b, c] is the world offset (a, -c, b) from the orbit target
    vis["/Cameras/default/rotated/<object>"].set_property("position", [1.6, 1.2, -1.2])
    if scene.n and at_time is None:
        vis.set_animation(anim, play=True, repetitions=(1_000_000 if loop else 1))
    return vis


def _pose_at(vis, scene: Scene, i: int, forces: bool) -> None:
    """Static state of sample ``i``: body poses, the contact points and arrows that carry load."""
    cb = scene.car_body_box.vertices
    _set_pose(vis["vehicle"]["car_body"], scene.car_body_position[i] + 0.5 * (cb.max(0) + cb.min(0)),
              scene.car_body_quaternion[i])
    for k in range(scene.frame_position.shape[1]):
        _set_pose(vis["vehicle"][f"bogie_{k}"], scene.frame_position[i, k], scene.frame_quaternion[i, k])
    scale = FORCE_ARROW_SCALE / max(scene.static_wheel_load, 1.0)
    arrows = {p: _MeshWithNormals(_arrow_mesh(c)) for p, c in PART_COLORS.items()}
    for w in range(scene.x.shape[1]):
        _set_pose(vis["vehicle"][f"wheelset_{w}"], scene.wheelset_position[i, w], scene.wheelset_quaternion[i, w])
        for slot in range(scene.contact_position.shape[2]):
            p = scene.contact_position[i, w, slot]
            if not np.isfinite(p[0]):
                continue
            part = CONTACT_PART[slot]
            name = CANDIDATE_NAMES[slot]
            node = vis["contacts"][f"wheelset_{w}"][name]
            node.set_object(g.Sphere(CONTACT_RADIUS), g.MeshLambertMaterial(color=_hex(PART_COLORS[part])))
            node.set_transform(_translation(p))
            if forces:
                f = scene.contact_force[i, w, slot] * scale
                an = vis["forces"][f"wheelset_{w}"][name]
                an.set_object(arrows[part], g.MeshLambertMaterial(color=_hex(PART_COLORS[part])))
                T = _quat_matrix(_rot_z_to(f[None])[0])
                T[:3, 2] *= max(float(np.linalg.norm(f)), 1e-4)
                T[:3, 3] = p
                an.set_transform(T)


def _quat_matrix(q) -> np.ndarray:
    x, y, z, w = (float(v) for v in q)
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return T


def _set_pose(node, p, q) -> None:
    T = _quat_matrix(q)
    T[:3, 3] = p
    node.set_transform(T)


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def replay_html(scene: Scene, **options) -> str:
    """The self-contained HTML page of the replay (``meshcat.Visualizer.static_html()``, no server); options as
    :func:`build_visualizer`."""
    return build_visualizer(scene, **options).static_html()


def write_html(scene: Scene, path, **options) -> Path:
    """Write :func:`replay_html` to ``path`` (atomically)."""
    from frogmbs.io.results_io import atomic_write_text

    return atomic_write_text(path, replay_html(scene, **options))


def start_server(timeout: float = 20.0):
    """Start meshcat's server bound to 127.0.0.1 (:mod:`viz._meshcat_server`) as a subprocess; returns
    ``(process, zmq_url, web_url)``."""
    import subprocess
    import sys
    import time

    proc = subprocess.Popen([sys.executable, "-u", "-m", "viz._meshcat_server"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True,
                            env={**os.environ, "FROGMBS_MESHCAT_PARENT": str(os.getpid()),
                                 "PYTHONPATH": os.pathsep.join(
                                     [str(Path(__file__).resolve().parents[1]), os.environ.get("PYTHONPATH", "")])})
    urls: dict[str, str] = {}
    t0 = time.monotonic()
    while len(urls) < 2:
        line = proc.stdout.readline().decode().strip()
        if "=" in line:
            k, v = line.split("=", 1)
            if k in ("zmq_url", "web_url"):
                urls[k] = v
        if proc.poll() is not None or time.monotonic() - t0 > timeout:
            proc.kill()
            raise RuntimeError(f"meshcat server did not start: {proc.stderr.read().decode()[-500:]}")
    return proc, urls["zmq_url"], urls["web_url"]


def serve(scene: Scene, *, open_browser: bool = False, block: bool = True, **options):
    """Open meshcat's live viewer (its server on 127.0.0.1, started as a subprocess) with the replay.

    Returns the Visualizer (``vis.url()`` is the page; stop the server with :func:`stop`) when ``block`` is
    False; otherwise prints the URL, waits until interrupted (Ctrl-C) and stops the server."""
    proc, zmq_url, web_url = start_server()
    try:
        vis = meshcat.Visualizer(zmq_url=zmq_url)
        vis.window.server_proc = proc
        build_visualizer(scene, vis, **options)
    except BaseException:
        proc.kill()
        raise
    if open_browser:
        vis.open()
    if not block:
        return vis
    import time

    import signal
    import threading

    # Ctrl-C, SIGTERM and SIGHUP only set a flag that the wait loop reads: an exception raised by a signal handler
    # can land inside ``proc.poll()`` while it holds the Popen's wait lock, and then ``stop`` waits on that lock
    # for ever (seen as a CLI that did not end within 20 s of SIGHUP). Installed before the URL is printed, so a
    # signal sent as soon as the URL appears is handled the same way.
    ended = threading.Event()

    def _end(signum, frame):
        ended.set()

    old = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)):
            old[sig] = signal.signal(sig, _end)
    print(f"meshcat replay at {web_url} (Ctrl-C to stop)", flush=True)
    try:
        while not ended.is_set() and proc.poll() is None:
            time.sleep(0.2)
    except KeyboardInterrupt:  # only where no handler could be installed (not the main thread)
        pass
    finally:
        stop(vis)
        for sig, h in old.items():
            signal.signal(sig, h)
    return None


def stop(vis) -> None:
    """Stop the meshcat server that :func:`serve` started for ``vis``."""
    proc = getattr(vis.window, "server_proc", None)
    if proc is not None and proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except Exception:  # noqa: BLE001
            proc.kill()
            proc.wait()


__all__ += ["stop", "start_server"]
