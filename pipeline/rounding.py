"""Numbers as a report prints them: a value rounded to the significance its standard error gives
it, and cells that Markdown will not misread."""

from __future__ import annotations

import math

STDERR_DIGITS = 2  # significant digits of a standard error (and so the last digit of its value)


MAX_DIGITS = 12  # significant digits a value is never printed beyond, however small its error


def _place(x: float, digits: int) -> int:
    """The decimal exponent of the last of ``digits`` significant digits of ``x`` > 0, after rounding
    (0.0996 to 2 digits is 0.10: its last digit is at 10⁻², not 10⁻³)."""
    place = math.floor(math.log10(x)) - (digits - 1)
    if round(x, -place) >= 10.0 ** (place + digits):
        place += 1
    return place


def with_stderr(value: float, stderr: float | None, digits: int = STDERR_DIGITS) -> tuple[str, str | None]:
    """(value, stderr) as text: the standard error to ``digits`` significant digits and the value to
    the same decimal place; both in scientific notation, on the exponent of the larger of the two,
    when that is outside 1e-3 ... 1e6. Without a finite, positive standard error, the value to 6
    significant digits and None."""
    if not math.isfinite(value):
        return str(value), None
    if stderr is None or not math.isfinite(stderr) or stderr <= 0:
        return f"{value:.6g}", None
    place = _place(stderr, digits)
    top = max(abs(value), 10.0 ** (place + digits - 1))
    exponent = math.floor(math.log10(top))
    if exponent - place >= MAX_DIGITS:  # an error far below the value's own precision
        return f"{value:.{MAX_DIGITS}g}", f"{stderr:.{digits}g}"
    if not -3 <= exponent < 6:
        decimals = max(0, exponent - place)
        scale = 10.0**exponent
        return f"{value / scale:.{decimals}f}e{exponent:+03d}", f"{stderr / scale:.{decimals}f}e{exponent:+03d}"
    if place >= 0:
        return f"{round(value, -place):.0f}", f"{round(stderr, -place):.0f}"
    return f"{value:.{-place}f}", f"{stderr:.{-place}f}"


def significant(x: float, digits: int = 4) -> float:
    """``x`` rounded to ``digits`` significant digits (0.0014999999999999998 -> 0.0015)."""
    if x == 0 or not math.isfinite(x):
        return x
    return round(x, digits - 1 - math.floor(math.log10(abs(x))))


def md_cell(text: object) -> str:
    """``text`` for a Markdown table cell: ``|`` escaped, line breaks as spaces."""
    return str(text).replace("\\", "\\\\").replace("|", "\\|").replace("\r", " ").replace("\n", " ")


def md_table(header: list[str], rows: list[list[object]]) -> list[str]:
    """A Markdown table's lines, every cell escaped (a header of n cells, a delimiter row of n)."""
    out = ["| " + " | ".join(md_cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        if len(r) != len(header):
            raise ValueError(f"a row of {len(r)} cells under a header of {len(header)}")
        out.append("| " + " | ".join(md_cell(c) for c in r) + " |")
    return out
