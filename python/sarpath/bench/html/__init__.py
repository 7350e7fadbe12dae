"""`sarpath report --html`: the report as one self-contained page, every
flight in a rotatable 3D view (:mod:`.views`), the report's tables
(:mod:`.markdown`), laid out in :mod:`.page`."""

from sarpath.bench.html.page import HEADLESS_CHROMIUM_ARGS, write_html_report

__all__ = ["HEADLESS_CHROMIUM_ARGS", "write_html_report"]
