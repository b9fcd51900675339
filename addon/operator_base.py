# What every operator under bpy.ops.polycube.* shares: poll() with the reason it is greyed out,
# one failure and one success path (status line + report), the source-mesh prologues, and the
# worker-thread path of the long ones (jobs.Runner: modal with progress and Esc in a window,
# blocking with Ctrl-C in background mode).
#
# Every operator works from Object and Edit Mode, returns {'CANCELLED'} on failure and is one
# undo step. Nothing here reads the global bpy.context.

import inspect
import traceback

from . import jobs, mesh_io, native, state

# Events a running job lets through to the viewport (navigation; nothing that edits).
_NAVIGATION = {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'TRACKPADPAN', 'TRACKPADZOOM',
               'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE', 'NDOF_MOTION'}


class Failure(Exception):
    """An expected failure: the message goes to the report and the source's status line."""

    def __init__(self, message, settings=None):
        super().__init__(message)
        self.message = message
        self.settings = settings


class PolycubeOperator:
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        problem = cls.unavailable(context)
        if problem:
            cls.poll_message_set(problem)
            return False
        return True

    @classmethod
    def unavailable(cls, context):
        """Why the operator cannot run here, or None. Cheap: poll() runs on every redraw."""
        if native.module() is None:
            return native.error() or "native module 'polycube' is not loaded"
        src = state.source_of(context.active_object)
        return state.object_problem(src) or cls.unavailable_for(src)

    @classmethod
    def unavailable_for(cls, src):
        """What else the operator needs of `src`, a usable source mesh: why not, or None."""
        return None

    # -- the shared paths -----------------------------------------------------------------

    def execute(self, context):
        # Expected failures raise Failure; anything else is a bug, but it must not surface as
        # a traceback in the user's face.
        try:
            result = self.run(context)
            if inspect.isgenerator(result):
                runner = jobs.Runner(result, _cancelled_type())
                result = runner.run_here()
                if result is None:
                    return self.cancelled()
            return result
        except Failure as f:
            return self.fail(f.message, f.settings)
        except Exception as exc:  # noqa: BLE001
            return self.internal_error(exc)

    def fail(self, message, settings=None):
        if settings is not None:
            settings.status = message
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

    def internal_error(self, exc):
        traceback.print_exc()
        return self.fail("Internal error in %s: %s: %s (details in the console)" % (
            self.bl_idname, type(exc).__name__, exc))

    def done(self, settings, message, notes=(), level='INFO'):
        """Success: the message (and notes) on the status line and in the report, each note
        also as a warning."""
        settings.status = message + (" (" + "; ".join(notes) + ")" if notes else "")
        for n in notes:
            self.report({'WARNING'}, n)
        self.report({level}, settings.status)
        return {'FINISHED'}

    def cancelled(self):
        self.report({'WARNING'}, "%s cancelled: nothing changed" % self.bl_label)
        return {'CANCELLED'}

    # -- prologues (raise Failure) --------------------------------------------------------

    def source(self, context):
        obj = state.source_of(context.active_object)
        problem = state.object_problem(obj)
        if problem:
            raise Failure(problem)
        return obj

    def source_data(self, context):
        """(source, data, warnings): the source resolved, the native module there, the mesh
        read (Edit Mode synced) and not empty."""
        obj = self.source(context)
        problem = state.native_problem()
        if problem:
            raise Failure(problem, obj.polycube)
        data, warnings, problem = state.read_source_checked(obj)
        if problem:
            raise Failure(problem, obj.polycube)
        return obj, data, warnings

    def mesher_data(self, context, group, verb):
        """(source, data, solve keywords, warnings): source_data(), then a graph is marked,
        the output of `group` (Object.polycube.<group>) is not in Edit Mode and
        mesher_inputs() accepts the polycube."""
        obj, data, warnings = self.source_data(context)
        settings = obj.polycube
        if len(data["seams"]) == 0:
            raise Failure(state.NO_GRAPH, settings)
        out = getattr(settings, group).object
        if out is not None and out.mode == 'EDIT':
            raise Failure("Leave Edit Mode of '%s' before %s" % (out.name, verb), settings)
        kwargs, msg = state.mesher_inputs(obj, data)
        if kwargs is None:
            raise Failure(msg, settings)
        return obj, data, kwargs, warnings


def _cancelled_type():
    return native.module().Cancelled


class JobOperator(PolycubeOperator):
    """An operator whose run() is a generator yielding one jobs.Work: in a window it runs
    modal (the Work in a worker thread, the progress bar and status text, Esc or right-click
    cancels); without one, execute() blocks (Ctrl-C cancels)."""

    def invoke(self, context, event):
        if context.window is None:
            return self.execute(context)
        try:
            steps = self.run(context)
            if not inspect.isgenerator(steps):
                return steps
            runner = jobs.Runner(steps, _cancelled_type())
        except Failure as f:
            return self.fail(f.message, f.settings)
        except Exception as exc:  # noqa: BLE001
            return self.internal_error(exc)
        if runner.finished:
            return runner.result
        runner.start()
        self._runner = runner
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 100)
        self._show(context)
        return {'RUNNING_MODAL'}

    def _show(self, context):
        r = self._runner
        step = (" %d/%d" % (r.done, r.total)) if r.total else ""
        text = "%s%s... (Esc to cancel)" % (r.work.label if r.work else self.bl_label, step)
        if r.cancelled:
            text = "Cancelling %s..." % self.bl_label
        context.window_manager.progress_update(100 * r.done // r.total if r.total else 0)
        if context.workspace is not None:
            context.workspace.status_text_set(text)
        if context.area is not None:
            context.area.header_text_set(text)

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        if context.area is not None:
            context.area.header_text_set(None)

    def modal(self, context, event):
        runner = self._runner
        if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
            runner.cancel()
        if event.type != 'TIMER' and not runner.cancelled:
            return {'PASS_THROUGH'} if event.type in _NAVIGATION else {'RUNNING_MODAL'}
        try:
            result = runner.poll()
        except Failure as f:
            self._end(context)
            return self.fail(f.message, f.settings)
        except Exception as exc:  # noqa: BLE001
            self._end(context)
            return self.internal_error(exc)
        if not runner.finished:
            self._show(context)
            return {'RUNNING_MODAL'}
        self._end(context)
        return result if result is not None else self.cancelled()


def validate_source(op, obj, data, warnings, prefix=""):
    """Validate the seams in `data` (read from obj) for operator `op`: statistics or problems
    on obj.polycube, the status line starting with `prefix`."""
    settings = obj.polycube
    if len(data["seams"]) == 0:
        settings.validated, settings.graph_ok = True, False
        state.store_problems(settings, [], 0, data)
        raise Failure(prefix + state.NO_GRAPH, settings)
    pc = native.module()
    try:
        res = pc.validate(data["V"], data["F"], data["seams"])
    except ValueError as exc:
        raise Failure(prefix + "Cannot validate: %s" % exc, settings)
    settings.validated = True
    settings.graph_ok = bool(res["ok"])
    state.store_problems(settings, res.get("errors", []), res.get("omitted", 0), data)
    notes = list(warnings)
    st = state.load_state(settings)
    if st is not None and st.get("fingerprint") != mesh_io.fingerprint(data):
        notes.append("mesh changed since the last Generate: Generate again")
    if not res["ok"]:
        n = len(settings.problems) + settings.problems_omitted
        raise Failure(prefix + "Invalid graph: %d problem(s), first: %s" % (
            n, settings.problems[0].message if len(settings.problems) else "?"), settings)
    state.store_stats(settings, res)
    return op.done(settings, prefix + (
        "Valid graph: %d nodes, %d arcs, %d patches, genus %d, %d inner loops, dimension %d"
        % (settings.nodes, settings.arcs, settings.patches, settings.genus,
           settings.inner_loops, settings.dimension)), notes)
