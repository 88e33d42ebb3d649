"""Drake's one-time notice that its TAMSI solver is deprecated, kept out of every command's output.

The default plant settings use TAMSI (`Scenario.plant_config`), so every process that builds a plant
would print the notice, and a command that refuses a bad input would print two lines instead of its
one. The README and the config say what the notice says: Drake's releases after 1.51 drop TAMSI,
and `drake_a1.validation` names the setting to choose where it is gone. Nothing else Drake logs is
touched.
"""

from __future__ import annotations

import logging

_NOTICE = "The TAMSI solver is deprecated"


class _WithoutTamsiNotice(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return _NOTICE not in record.getMessage()


def install() -> None:
    """Adds the filter to the "drake" logger, once (pydrake routes Drake's messages there)."""
    logger = logging.getLogger("drake")
    if not any(isinstance(f, _WithoutTamsiNotice) for f in logger.filters):
        logger.addFilter(_WithoutTamsiNotice())
