"""A composed Hydra config as its checked dataclasses."""

from __future__ import annotations


def typed(cfg):
    """The config as its schema's dataclasses (each ``__post_init__`` checks its values); a
    bad value or a missing required one becomes a one-line :class:`UserError`."""
    from omegaconf import OmegaConf
    from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

    from mtpi.core.errors import UserError

    try:
        return OmegaConf.to_object(cfg)
    except MissingMandatoryValue as e:
        raise UserError(f"{e.full_key}= is required (it has no default); give it a value") from None
    except (ValueError, OmegaConfBaseException) as e:
        raise UserError(str(e).splitlines()[0]) from None
