"""One item of the report: what the paper shows, and ours."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Entry"]


@dataclass
class Entry:
    """One item of the report: what the paper shows, and ours."""

    title: str
    section: str
    text: str = ""
    images: list[str] = field(default_factory=list)
    markdown: str = ""
    missing: str = ""
    links: list[tuple[str, str]] = field(default_factory=list)
    """(text, relative path) of pages beside the report, e.g. a run's replay page."""
