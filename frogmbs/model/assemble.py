"""Exudyn assembly of the vehicle/frog model and the one function that runs the solver.

The model (a fresh ``SystemContainer`` per run; nothing global, so runs in parallel processes never share state):

- seven ``ObjectRigidBody`` on ``NodeRigidBodyRotVecLG`` nodes: car body, two bogie frames, four wheelsets,
  positioned in a frame that moves with the vehicle at the constant speed V. The forward motion is prescribed:
  the x-translation of every body is held by a ``CoordinateConstraint`` to ground (eliminated by the explicit
  solver), so each body keeps 5 DOF (lateral, vertical, roll, pitch, yaw; paper Table 1). A uniform translation
  adds no inertia forces, so the moving frame is exact on straight track; the position along the frog enters only
  the contact look-up (``x = x_car(t) + x_j``).
- Wheelset spin: the nominal spin ``V / r0`` is kinematic (it enters the creepages and the gyroscopic moments in
  the contact kernel); the wheelset body's rotation about its axle is the spin *perturbation* (its "pitch" DOF),
  driven by the longitudinal creep forces, so each wheelset rolls freely at the speed its rolling radii demand.
  The primary suspension acts at points on the axle line, so the perturbation angle never moves the axle boxes.
- C++ spring-damper connectors (``ObjectConnectorCartesianSpringDamper``) for the primary suspension (two per
  wheelset), the air springs (two per bogie), one lateral damper and two yaw dampers per bogie. The springs are
  preloaded (``offset``) with their static loads, so the reference configuration with the wheelsets at their
  static height is in equilibrium under gravity.
- eight rail masses as ``NodeGenericODE2`` with three coordinates each (lateral, vertical, roll).
- ONE ``ObjectGenericODE2`` spanning the wheelset, rail, frame and car-body nodes, carrying the rail masses in its
  constant mass matrix and all wheel/rail, check-rail and rail-support forces in its ``forceUserFunction``, which
  forwards to the compiled :func:`frogmbs.model.wheelrail.contact_forces_nb` (one numba call for all eight
  wheels). The frame and car-body nodes only let the kernel record their motion. On the flexible track the
  modal coordinates are one more ``NodeGenericODE2`` with an ``ObjectGenericODE2`` of their own (unit modal masses),
  whose force vector the contact object's user function sets at every evaluation (:data:`MODAL_OBJECT`).
- explicit RK4 (``RK44``) at a fixed step, the fast Exudyn module, no solution file, no sensors.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ._exudyn import exudyn as exu
from ._exudyn import items as ii
from .curving import suspension_elements
from .parameters import GRAVITY, VehicleParameters
from .rails import RailParameters
from .wheelrail import N_ALL, N_COORDS, N_WHEELSETS, KernelData, body_record_columns, contact_forces_nb

__all__ = ["VehicleModel", "SolveOutcome", "build_vehicle_model"]

#: The flexible track's modal coordinates as an object of their own (explicit RK4 only): the contact object's
#: user function then exchanges only the vehicle's and the equivalent rails' coordinates with Exudyn as Python
#: lists, reads the modes' from the system state and gives their forces to that object's force vector
#: (:func:`build_vehicle_model`; the same results, bit for bit, tested; docs/dynamics.md 12.5). False: the modes
#: are coordinates of the contact object (as for the implicit integrator, whose numerical Jacobian needs them there).
MODAL_OBJECT = True

@dataclass
class SolveOutcome:
    """What :meth:`VehicleModel.solve` reports."""

    completed: bool
    """True if every requested step was taken."""
    steps: int
    """Steps taken. [-]"""
    wall_time: float
    """Wall time of the solver call. [s]"""
    message: str = ""
    """Why the run stopped early ('' if it did not)."""
    cpu_time: float = float("nan")
    """CPU time of the process during the solver call (``time.process_time``; all its threads). [s]"""


class VehicleModel:
    """An assembled Exudyn model of one run (build with :func:`build_vehicle_model`)."""

    def __init__(self, SC, mbs, kernel: KernelData, n_rec: int, frozen: np.ndarray | None, flexible=None):
        self.SC = SC
        self.mbs = mbs
        self.kernel = kernel
        self.rec = np.full((n_rec, body_record_columns() + 15), np.nan)
        self.flags = np.zeros(4, dtype=np.int64)
        self.fvals = np.zeros(2)
        self._frozen = frozen
        self._stop_reason = ""
        self.contact_object = -1
        self.flexible = flexible
        self._split = False
        self._modal_at = [-1, 0, 0]
        #: [contact object] when the force function runs on a driver object (:data:`DRIVER_OBJECT`), else [-1]
        self._driver_for = [-1]
        #: the split arrangement's global indices: the contact object's coordinates, and (first modal index, number
        #: of system coordinates); filled after ``Assemble`` (:func:`build_vehicle_model`)
        self._ltg = np.zeros(N_ALL, dtype=np.int64)
        self._mod = np.array([-1, -1], dtype=np.int64)
        self.linear_solver = "EXUdense" if flexible is None else "EigenSparse"
        #: what the force function caches during one solve (emptied at its end; :meth:`_force_function`)
        self._hot: list = []

    def _force_function(self):
        k = self.kernel
        rec, flags, fvals = self.rec, self.flags, self.fvals
        out = np.zeros(N_ALL)
        tab, xg, gap0, par, rk, rc, model, cforce = k.tab, k.xg, k.gap0, k.par, k.rk, k.rc, k.model, k.cforce
        asarray = np.asarray
        kern = contact_forces_nb
        if self._frozen is not None:
            frozen = self._frozen

            def force(mbs, t, itemIndex, q, q_t):
                return frozen
            return force
        if self.flexible is not None:
            from .flexkernel import flexible_forces_nb

            a1, a2 = self.flexible.args()
            fout = np.zeros(self.flexible.n_all)

            fromiter, f64, n = np.fromiter, np.float64, self.flexible.n_all

            if self._split:
                # the modes are an object of their own (MODAL_OBJECT): the kernel reads the contact object's and the
                # modes' coordinates from the system's current state (the stage being evaluated; the same values as
                # the lists Exudyn passes, bit for bit), through the global indices filled at assembly, and takes
                # all its arrays as one numba object (flexkernel.SplitArgs: one argument to unbox, not 38); the
                # modal forces go to the force vector of their object, which Exudyn evaluates after this one (both
                # shown by the bit-equal results of the two arrangements, tests/test_track_flexible.py)
                from .flexkernel import flexible_forces_split_nb

                st = self.flexible.split_args(self._ltg, self._mod, fout, rec, flags, fvals)
                fa, fm = fout[:N_ALL], fout[N_ALL:]
                at = self._modal_at  # [modal object, first and end global ODE2 index], set at assembly
                # per solve (filled at the first call, emptied by solve(): held beyond it, the system's accessors
                # would make a reference cycle through the C++ system that the garbage collector cannot see): the
                # state accessors, the parameter setter and the kernel's compiled entry point (numba's type
                # dispatch skipped, about 8 % of a call; the same compiled code, so the same results)
                hot = self._hot
                drv = self._driver_for

                def force(mbs, t, itemIndex, q, q_t):
                    if not hot:
                        sd = mbs.systemData
                        qs, vs = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
                        flexible_forces_split_nb(t, qs, vs, st)
                        hot.extend((sd.GetODE2Coordinates, sd.GetODE2Coordinates_t, mbs.SetObjectParameter,
                                    compiled_entry(flexible_forces_split_nb, (t, qs, vs, st))))
                    else:
                        hot[3](t, hot[0](), hot[1](), st)
                    if drv[0] >= 0:  # on the driver object: all forces are the contact object's force vector
                        hot[2](drv[0], "forceVector", fout)
                        return zero
                    hot[2](at[0], "forceVector", fm)
                    return fa.tolist()
                zero = [0.0]
                return force

            def force(mbs, t, itemIndex, q, q_t):
                # Exudyn passes lists and takes a list back faster than an array: np.fromiter with the count given
                # converts them faster than np.array (itself 4x faster than np.asarray) and tolist() returns one;
                # the same values either way (docs/dynamics.md 12.5)
                flexible_forces_nb(t, fromiter(q, f64, n), fromiter(q_t, f64, n), *a1, fout, rec, flags, fvals, *a2)
                return fout.tolist()
            return force

        def force(mbs, t, itemIndex, q, q_t):
            kern(t, asarray(q), asarray(q_t), tab, xg, gap0, par, rk, rc, model, out, rec, flags, fvals, cforce)
            return out
        return force

    def solve(self, n_steps: int, step_size: float, *, max_wall_time: float = 120.0,
              progress: Callable[[float], None] | None = None, integrator: str = "rk4",
              spectral_radius: float = 0.9) -> SolveOutcome:
        """Integrate ``n_steps`` RK4 steps of ``step_size`` [s] from t = 0 (the only solver call of frogmbs).

        The run stops early (``completed=False``) when the contact kernel raises a failure flag, when the wall
        time exceeds ``max_wall_time`` [s], or when Exudyn reports an error; nothing is raised.
        ``progress(fraction)`` is called about every 1 % of the steps. ``integrator='generalized_alpha'``
        uses Exudyn's implicit generalised-alpha solver (``spectral_radius`` at infinite frequency, modified
        Newton, numerical Jacobian of the contact object) instead of RK4 (docs/dynamics.md section 12.4).
        """
        mbs = self.mbs
        flags = self.flags
        t_wall0 = time.perf_counter()
        t_cpu0 = time.process_time()
        count = [0]
        stop = [""]
        every = max(1, n_steps // 100)

        # The pre-step function must not reference ``self``: Exudyn keeps it inside the C++ system, out of
        # Python's garbage collector's sight, so a closure over ``self`` (which holds the SystemContainer) makes
        # a reference cycle that is never freed (the record array and the packed tables, ~12 MB a run, leaked).
        def pre_step(mbs_, t):
            if flags[0] != 0:
                return False
            count[0] += 1
            if count[0] % every == 0:
                if time.perf_counter() - t_wall0 > max_wall_time:
                    stop[0] = f"wall time above the limit of {max_wall_time:g} s"
                    return False
                if progress is not None:
                    progress(count[0] / n_steps)
            return True

        mbs.SetPreStepUserFunction(pre_step)
        s = exu.SimulationSettings()
        ti = s.timeIntegration
        ti.numberOfSteps = int(n_steps)
        ti.startTime = 0.0
        ti.endTime = n_steps * step_size
        ti.verboseMode = 0
        ti.adaptiveStep = False
        ti.automaticStepSize = False
        ti.reuseConstantMassMatrix = True
        ti.explicit.computeEndOfStepAccelerations = False
        ti.explicit.useLieGroupIntegration = True
        ti.explicit.eliminateConstraints = True
        ti.solverType = exu.DynamicSolverType.RK44
        if integrator == "generalized_alpha":
            ti.solverType = exu.DynamicSolverType.GeneralizedAlpha
            ti.generalizedAlpha.spectralRadius = spectral_radius
            ti.generalizedAlpha.computeInitialAccelerations = True
            ti.generalizedAlpha.lieGroupAddTangentOperator = True
            ti.newton.useModifiedNewton = True
            ti.newton.relativeTolerance = 1e-6
            ti.newton.absoluteTolerance = 1e-4  # the default 1e-10 stalls Newton (domain notes)
            ti.newton.maxIterations = 25
        s.solution.file.write = False
        s.solution.sensors.active = False
        s.linearSolver.solverType = getattr(exu.LinearSolverType, self.linear_solver)
        if self._split:
            s.parallel.numberOfThreads = 1  # objects evaluated in order (the modal object after the contact object)
        s.show.computationTime = False
        s.show.globalTimers = False
        solver = exu.MainSolverExplicit() if integrator == "rk4" else exu.MainSolverImplicitSecondOrder()
        message = ""
        try:
            ok = solver.SolveSystem(mbs, s)
            if not ok:
                message = "solver error: " + (solver.GetErrorString() or "Exudyn explicit solver did not finish")
        except Exception as err:  # Exudyn raises its own error classes; any of them ends the run
            message = f"solver error: {type(err).__name__}: {err}"
        finally:
            mbs.SetPreStepUserFunction(0)  # drop the callback (and what it holds, e.g. the progress bar)
            self._hot.clear()  # the force function's accessors of this system (no cycle through the C++ side)
        self._stop_reason = stop[0]
        wall = time.perf_counter() - t_wall0
        cpu = time.process_time() - t_cpu0
        steps = int(round(mbs.systemData.GetTime() / step_size))
        self._record_final_state(steps, step_size)
        if not message and self._stop_reason:
            message = self._stop_reason
        completed = steps >= n_steps and not message and flags[0] == 0
        return SolveOutcome(completed=completed, steps=steps, wall_time=wall, message=message, cpu_time=cpu)


    def _record_final_state(self, steps: int, step_size: float) -> None:
        """Rewrite the last record row from the accepted final state (the solver's last call is a predictor)."""
        if self._frozen is not None or not (0 <= steps < self.rec.shape[0]):
            return
        try:
            sd = self.mbs.systemData
            ltg = np.asarray(sd.GetObjectLTGODE2(self.contact_object), dtype=int)
            q = np.asarray(sd.GetODE2Coordinates())[ltg]
            qt = np.asarray(sd.GetODE2Coordinates_t())[ltg]
            if self._split and self._driver_for[0] < 0:  # the modes in an object of their own
                _, i0, i1 = self._modal_at
                q = np.concatenate([q, np.asarray(sd.GetODE2Coordinates())[i0:i1]])
                qt = np.concatenate([qt, np.asarray(sd.GetODE2Coordinates_t())[i0:i1]])
        except Exception:  # pragma: no cover - a failed solver may leave no state
            return
        if np.all(np.isfinite(q)) and np.all(np.isfinite(qt)):
            flags = self.flags.copy()
            self.kernel.evaluate(steps * step_size, q, qt, rec=self.rec, flags=flags, fvals=self.fvals.copy())


#: With :data:`MODAL_OBJECT`: the user function on an object of one idle coordinate added before the contact
#: object, and the contact object (the modes among its coordinates again) without one: the function sets the contact
#: object's whole force vector parameter from the kernel (one parameter call a stage instead of two). Exudyn passes
#: every user function its object's coordinates as two Python lists and converts the list it returns, so this
#: exchanges 1 + 1 + 1 floats a stage instead of 66 + 66 + 66 (about 7 % of the flexible crossing's instructions;
#: the same results, bit for bit, tested). Exudyn evaluates the objects in order on one thread (the solve sets one).
DRIVER_OBJECT = True


def compiled_entry(dispatcher, args):
    """The compiled entry point of the numba function ``dispatcher`` for the types of ``args`` (as numba types
    them): calling it skips the dispatcher's type resolution, and runs the same machine code. The dispatcher
    itself where numba has no overload for exactly these types (nothing is compiled here)."""
    try:
        from numba import typeof

        return dispatcher.overloads[tuple(typeof(a) for a in args)].entry_point
    except (AttributeError, KeyError, TypeError, ValueError):  # pragma: no cover - another numba's internals
        return dispatcher


def build_vehicle_model(vehicle: VehicleParameters, rails: RailParameters, kernel: KernelData,
                        q0: np.ndarray, v0: np.ndarray, n_rec: int, *,
                        frozen_forces: np.ndarray | None = None, frozen_in_cpp: bool = False,
                        flexible=None, split_modes: bool = True) -> VehicleModel:
    """Assemble a fresh Exudyn system of the vehicle on its rails.

    Parameters
    ----------
    vehicle, rails : VehicleParameters, RailParameters
        Model parameters (validated by the caller).
    kernel : KernelData
        Packed table and parameters of the contact kernel.
    q0, v0 : ndarray, shape (N_ALL,)
        Initial coordinates and velocities in the contact object's order (wheelsets, rails, car body, frames),
        as displacements from the reference configuration (wheelset angular velocities body-fixed). [m, rad, m/s,
        rad/s]
    n_rec : int
        Number of rows of the record (steps + 1).
    frozen_forces : ndarray, optional
        Benchmark aid: a constant force vector returned by the user function instead of calling the kernel.
    frozen_in_cpp : bool
        With ``frozen_forces``: give the constant vector to Exudyn as the object's ``forceVector`` and register
        no Python user function at all (the pure C++ floor).
    flexible : FlexKernel, optional
        Flexible track (``track.model = "flexible"``, :mod:`frogmbs.model.flexkernel`): its modal coordinates
        (unit modal masses) are one more ``NodeGenericODE2`` of the contact object, after the frames; ``q0, v0``
        then include them. ``kernel`` is then the :class:`~frogmbs.model.flexkernel.FlexKernel`.
    split_modes : bool
        With ``flexible``: the modal coordinates as an object of their own after the contact object
        (:data:`MODAL_OBJECT`; for explicit RK4 only: pass False for the implicit integrator).
    """
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    v = vehicle
    r0 = v.nominal_radius
    ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground_x = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def body(x, z, p, i0):
        n = mbs.AddNode(ii.NodeRigidBodyRotVecLG(
            referenceCoordinates=[x, 0.0, z, 0.0, 0.0, 0.0],
            initialCoordinates=list(map(float, q0[i0:i0 + 6])),
            initialVelocities=list(map(float, v0[i0:i0 + 6]))))
        b = mbs.AddObject(ii.ObjectRigidBody(nodeNumber=n, mass=p.mass,
                                             inertia=[p.roll_inertia, p.pitch_inertia, p.yaw_inertia, 0, 0, 0]))
        mx = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
        mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=[m_ground_x, mx]))
        mm = mbs.AddMarker(ii.MarkerBodyMass(bodyNumber=b))
        mbs.AddLoad(ii.LoadMassProportional(markerNumber=mm, loadVector=[0.0, 0.0, -GRAVITY]))
        return n, b

    xw = v.wheelset_positions
    xf = v.frame_positions
    hc, hf, hs, hd = v.car_body.cg_height, v.frame.cg_height, v.secondary_height, v.damper_height
    ws = [body(xw[j], r0, v.wheelset, 6 * j) for j in range(N_WHEELSETS)]
    car = body(0.0, hc, v.car_body, N_COORDS)
    frames = [body(xf[f], hf, v.frame, N_COORDS + 6 + 6 * f) for f in range(2)]

    def marker(b, pos):
        return mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=b, localPosition=list(map(float, pos))))

    def spring(m_low, m_up, k, c, preload=0.0):
        mbs.AddObject(ii.ObjectConnectorCartesianSpringDamper(
            markerNumbers=[m_low, m_up], stiffness=list(k), damping=list(c),
            offset=[0.0, 0.0, preload / k[2] if preload else 0.0]))

    bodies = [b for _, b in ws] + [car[1]] + [b for _, b in frames]  # the indices of suspension_elements
    for e in suspension_elements(v):
        spring(marker(bodies[e.lower], e.lower_point), marker(bodies[e.upper], e.upper_point),
               e.stiffness, e.damping, e.preload)

    rail_nodes = []
    for j in range(N_WHEELSETS):
        for s in range(2):
            i0 = 6 * N_WHEELSETS + 6 * j + 3 * s
            rail_nodes.append(mbs.AddNode(ii.NodeGenericODE2(
                numberOfODE2Coordinates=3, referenceCoordinates=[0.0, 0.0, 0.0],
                initialCoordinates=list(map(float, q0[i0:i0 + 3])),
                initialCoordinates_t=list(map(float, v0[i0:i0 + 3])))))
    triplets = []
    for j in range(N_WHEELSETS):
        for s in range(2):
            rs = rails.side(s)
            i0 = 6 * N_WHEELSETS + 6 * j + 3 * s
            triplets += [[i0, i0, rs.mass_lateral], [i0 + 1, i0 + 1, rs.mass_vertical],
                         [i0 + 2, i0 + 2, rs.roll_inertia]]
    n_obj = N_ALL
    extra = []
    split = flexible is not None and split_modes and MODAL_OBJECT and frozen_forces is None
    driver = split and DRIVER_OBJECT
    if split and not driver:
        nm = flexible.n_all - N_ALL
        modal_node = mbs.AddNode(ii.NodeGenericODE2(
            numberOfODE2Coordinates=nm, referenceCoordinates=[0.0] * nm,
            initialCoordinates=list(map(float, q0[N_ALL:N_ALL + nm])),
            initialCoordinates_t=list(map(float, v0[N_ALL:N_ALL + nm]))))
    elif flexible is not None:
        nm = flexible.n_all - N_ALL
        extra.append(mbs.AddNode(ii.NodeGenericODE2(
            numberOfODE2Coordinates=nm, referenceCoordinates=[0.0] * nm,
            initialCoordinates=list(map(float, q0[N_ALL:N_ALL + nm])),
            initialCoordinates_t=list(map(float, v0[N_ALL:N_ALL + nm])))))
        triplets += [[N_ALL + k, N_ALL + k, 1.0] for k in range(nm)]
        n_obj = N_ALL + nm
    mass = exu.MatrixContainer()
    mass.SetWithSparseMatrix(triplets, numberOfRows=n_obj, numberOfColumns=n_obj, useDenseMatrix=False)
    model = VehicleModel(SC, mbs, kernel, n_rec, frozen_forces, flexible=flexible)
    model._split = split
    nodes = [n for n, _ in ws] + rail_nodes + [car[0]] + [n for n, _ in frames] + extra
    if frozen_forces is not None and frozen_in_cpp:
        obj = mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=mass,
                                                 forceVector=list(map(float, frozen_forces))))
    elif driver:
        # a one-coordinate object before the contact object carries the user function; Exudyn then passes it
        # two one-entry lists instead of the contact object's 66-entry ones, and the contact object's forces (the
        # modes' with them: they are its coordinates) are its force vector parameter, set by that function
        # (evaluated first: objects in order, one thread)
        drv_node = mbs.AddNode(ii.NodeGenericODE2(numberOfODE2Coordinates=1, referenceCoordinates=[0.0],
                                                  initialCoordinates=[0.0], initialCoordinates_t=[0.0]))
        dm = exu.MatrixContainer()
        dm.SetWithSparseMatrix([[0, 0, 1.0]], numberOfRows=1, numberOfColumns=1, useDenseMatrix=False)
        mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[drv_node], massMatrix=dm,
                                           forceUserFunction=model._force_function()))
        obj = mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=mass, forceVector=[0.0] * n_obj))
        model._driver_for[0] = int(obj)
    else:
        obj = mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=mass,
                                                 forceUserFunction=model._force_function()))
    model.contact_object = obj
    if split and not driver:
        mm = exu.MatrixContainer()
        mm.SetWithSparseMatrix([[k, k, 1.0] for k in range(nm)], numberOfRows=nm, numberOfColumns=nm,
                               useDenseMatrix=False)
        mo = mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[modal_node], massMatrix=mm, forceVector=[0.0] * nm))
        model._modal_node = modal_node
    mbs.Assemble()
    if split:
        # the kernel gathers the vehicle's and rails' coordinates through _ltg, the modes' from _mod[0] on
        i0 = int(mbs.GetNodeODE2Index(extra[-1] if driver else modal_node))
        model._modal_at[:] = [-1 if driver else mo, i0, i0 + nm]
        model._ltg[:] = np.asarray(mbs.systemData.GetObjectLTGODE2(obj), dtype=np.int64)[:N_ALL]
        model._mod[:] = [i0, mbs.systemData.ODE2Size()]
    return model
