"""A composed Hydra config as its checked dataclasses."""

from __future__ import annotations

import dataclasses


def typed(cfg):
    """The config as its schema's dataclasses (each ``__post_init__`` checks its values); a
    bad value, a missing required one or a key its schema lacks (``+trainer.stepz=3``, which
    OmegaConf would set on the dataclass unread) becomes a one-line :class:`UserError`."""
    from omegaconf import OmegaConf
    from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

    from mtpi.core.errors import UserError

    refuse_added_keys(cfg)
    try:
        return OmegaConf.to_object(cfg)
    except MissingMandatoryValue as e:
        raise UserError(f"{e.full_key}= is required (it has no default); give it a value") from None
    except (ValueError, OmegaConfBaseException) as e:
        raise UserError(str(e).splitlines()[0]) from None


def refuse_added_keys(node, path: str = "") -> None:
    """UserError for a key in a dataclass-typed node that its dataclass has no field for."""
    from omegaconf import DictConfig, OmegaConf

    from mtpi.core.errors import UserError, unknown_key

    if not isinstance(node, DictConfig) or node._is_none() or node._is_missing():
        return  # (no schema here holds a list of dataclasses)
    schema = OmegaConf.get_type(node)
    fields = (
        [f.name for f in dataclasses.fields(schema)] if dataclasses.is_dataclass(schema) else None
    )
    for key, value in node.items_ex(resolve=False):
        where = f"{path}.{key}" if path else str(key)
        if fields is not None and key not in fields:
            raise UserError(unknown_key(where, path or "the config", key, fields))
        refuse_added_keys(value, where)


def plain(value):
    """A dataclass instance as the plain dict of its fields, in their order; anything else
    unchanged. ``OmegaConf.to_object`` makes a built-in policy's config (schema
    ``mtpi.policies.NAME.config``) its dataclass, also under an ``Any`` field: the ``policy``
    fields of the training and evaluation schemas turn it back into the dict that
    ``instantiate``, the registry's checks and a checkpoint read."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    return value
