"""Progress lines of the student stage's long parts (imitation, fine-tuning): elapsed time and ETA."""


def progress_text(done: float, total: float, elapsed_s: float, part: str = "") -> str:
    """`<elapsed> min, <part> ETA <remaining> min` for a progress line: the time left for `total` units of work
    of which `done` took `elapsed_s`, extrapolated at the rate so far (`ETA ?` before any progress)."""
    label = f"{part} ETA" if part else "ETA"
    if done <= 0 or elapsed_s <= 0:
        return f"{elapsed_s / 60:.1f} min, {label} ?"
    remaining = max(total - done, 0) * elapsed_s / done
    return f"{elapsed_s / 60:.1f} min, {label} {remaining / 60:.1f} min"
