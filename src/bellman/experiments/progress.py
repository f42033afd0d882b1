"""Progress bars for the experiment drivers: tqdm's, switched off in headless builds.

``make report`` sets ``TQDM_DISABLE=1``. tqdm honours it in a terminal, but its notebook bar
(chosen by ``tqdm.auto`` inside Jupyter) does not, and draws a widget whose model id is random,
so two builds of one commit would write different executed notebooks. The drivers therefore ask
for their bars here.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

from tqdm.auto import tqdm

_OFF = ("", "0", "false", "False")


def progress_bar(iterable: Iterable[Any] | None = None, *, enabled: bool, **kwargs: Any) -> Any:
    """``tqdm.auto.tqdm(iterable, **kwargs)``, off unless ``enabled`` and ``TQDM_DISABLE`` unset."""
    off = not enabled or os.environ.get("TQDM_DISABLE", "") not in _OFF
    return tqdm(iterable, disable=True if off else None, **kwargs)
