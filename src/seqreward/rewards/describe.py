"""The text of ``seqreward methods``: every reward method with each option it accepts."""

from __future__ import annotations

from collections.abc import Sequence

from seqreward.rewards.methods import METHODS


def describe_methods(names: Sequence[str]) -> str:
    """Each method of :data:`seqreward.METHODS` with every option it accepts, its default and
    one line of meaning, read from the registry itself (so the listing cannot drift)."""
    lines = []
    for name in names:
        method = METHODS[name]
        release = f" [defaults: {method.release}]" if method.release else ""
        lines.append(f"{name}: {method.summary}{release}")
        for option, default in method.options.items():
            text = f"{option}={default}"
            lines.append(f"    {text:<24}{method.option_doc(option) or '(undocumented)'}")
    return "\n".join(lines)
