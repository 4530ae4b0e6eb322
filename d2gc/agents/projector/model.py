"""The projector Ψ: a small transformer whose sequence is the 122 design parameters, one token
each (:mod:`d2gc.agents.projector.tokens`), conditioned on a frozen sentence encoder's features.

Decoding follows the question flow in two passes over the same network:

1. the *switches* (garment type, sleeveless, strapless, asymmetry, collar piece, cuff types ...)
   are predicted from the text alone, every parameter token reading ``[MASK]``;
2. the switches are written in (their predicted values; the true ones in training) and every
   other parameter is predicted, now knowing which garment it belongs to.

Each parameter's logits are masked to its valid ids. Two ways to condition on the text:

* ``prefix``: the pooled sentence vector becomes a few tokens in front of the sequence;
* ``cross``: every layer cross-attends to the encoder's token states.

Cross-attention ships: it was better on every held-out figure (``weights/MODEL_CARD.md``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import torch
from torch import nn

from d2gc.agents.projector import tokens
from d2gc.inputs.params import PARAMS

CONDITIONINGS = ("prefix", "cross")


@dataclass(frozen=True)
class ProjectorConfig:
    conditioning: str = "cross"
    width: int = 256
    layers: int = 4
    heads: int = 8
    text_width: int = 384
    prefix_tokens: int = 4
    dropout: float = 0.1
    #: parameter paths in token order (the table's order); the switches among them by path
    params: tuple[str, ...] = field(default_factory=lambda: tuple(p.path for p in PARAMS))
    switches: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "ProjectorConfig":
        return cls(**{**data, "params": tuple(data["params"]), "switches": tuple(data["switches"])})


class Projector(nn.Module):
    def __init__(self, config: ProjectorConfig):
        super().__init__()
        if config.conditioning not in CONDITIONINGS:
            raise ValueError(f"conditioning {config.conditioning!r}: choose from {CONDITIONINGS}")
        from d2gc.inputs.params import BY_PATH

        self.config = config
        params = [BY_PATH[path] for path in config.params]
        n, width = len(params), config.width
        self.param_embedding = nn.Parameter(torch.randn(n, width) * 0.02)
        # one value table shared by all parameters (+1: the [MASK] id); the parameter's own
        # embedding tells the network which parameter a value belongs to
        self.value_embedding = nn.Embedding(tokens.VOCAB + 1, width)
        self.text_in = nn.Linear(config.text_width, width)
        if config.conditioning == "prefix":
            self.prefix = nn.Linear(config.text_width, config.prefix_tokens * width)
            layer = nn.TransformerEncoderLayer(width, config.heads, 4 * width, config.dropout,
                                               batch_first=True, norm_first=True, activation="gelu")
            self.body = nn.TransformerEncoder(layer, config.layers, enable_nested_tensor=False)
        else:
            layer = nn.TransformerDecoderLayer(width, config.heads, 4 * width, config.dropout,
                                               batch_first=True, norm_first=True, activation="gelu")
            self.body = nn.TransformerDecoder(layer, config.layers)
        self.norm = nn.LayerNorm(width)
        self.head = nn.Linear(width, tokens.VOCAB)
        mask = torch.tensor(tokens.valid_mask(params))
        self.register_buffer("invalid", ~mask, persistent=False)
        is_switch = torch.tensor([path in set(config.switches) for path in config.params])
        self.register_buffer("is_switch", is_switch, persistent=False)

    @property
    def mask_id(self) -> int:
        return tokens.VOCAB

    def logits(self, inputs: torch.Tensor, text: torch.Tensor, text_mask: torch.Tensor,
               pooled: torch.Tensor, only: torch.Tensor | None = None) -> torch.Tensor:
        """``inputs`` (batch, 122) value ids or :attr:`mask_id` -> masked logits (batch, 122, VOCAB);
        ``only``: the token positions to run (the others are left out of the sequence)."""
        param_embedding, invalid = self.param_embedding, self.invalid
        if only is not None:
            inputs, param_embedding, invalid = inputs[:, only], param_embedding[only], invalid[only]
        x = self.value_embedding(inputs) + param_embedding[None]
        if self.config.conditioning == "prefix":
            b = x.shape[0]
            prefix = self.prefix(pooled).view(b, self.config.prefix_tokens, -1)
            y = self.body(torch.cat([prefix, x], dim=1))[:, self.config.prefix_tokens:]
        else:
            memory = self.text_in(text)
            y = self.body(x, memory, memory_key_padding_mask=~text_mask)
        out = self.head(self.norm(y))
        return out.masked_fill(invalid[None], torch.finfo(out.dtype).min)

    @property
    def switch_positions(self) -> torch.Tensor:
        return self.is_switch.nonzero().flatten()

    def stage_inputs(self, targets: torch.Tensor | None, batch: int, device) -> tuple[torch.Tensor, torch.Tensor]:
        """(stage-1 inputs: all [MASK]; stage-2 inputs: the switches' ids, [MASK] elsewhere)."""
        masked = torch.full((batch, len(self.config.params)), self.mask_id, dtype=torch.long, device=device)
        if targets is None:
            return masked, masked
        return masked, torch.where(self.is_switch[None], targets, masked)

    @torch.inference_mode()
    def predict(self, text: torch.Tensor, text_mask: torch.Tensor, pooled: torch.Tensor) -> torch.Tensor:
        """The two passes: switches from the text, then the rest given the switches -> ids (batch, 122)."""
        ids, _ = self.stage_inputs(None, text.shape[0], text.device)
        only = self.switch_positions
        ids[:, only] = self.logits(ids, text, text_mask, pooled, only).argmax(-1)
        rest = self.logits(ids, text, text_mask, pooled).argmax(-1)
        return torch.where(self.is_switch[None], ids, rest)


def loss(model: Projector, targets: torch.Tensor, active: torch.Tensor, text: torch.Tensor,
         text_mask: torch.Tensor, pooled: torch.Tensor) -> tuple[torch.Tensor, dict]:
    """Cross-entropy on the active parameters only: the switches in pass 1 (the switch tokens
    alone, all ``[MASK]``), the rest in pass 2 (every token, the switches' true ids written in)."""
    first, second = model.stage_inputs(targets, targets.shape[0], targets.device)
    only = model.switch_positions
    switch = model.is_switch[None].expand_as(active)
    passes = (("switches", first, only, targets[:, only], active[:, only]),
              ("rest", second, None, targets, active & ~switch))
    parts = {}
    for name, inputs, positions, wanted, scored in passes:
        logits = model.logits(inputs, text, text_mask, pooled, positions).float()
        per_token = nn.functional.cross_entropy(logits.transpose(1, 2), wanted, reduction="none")
        parts[name] = (per_token * scored).sum() / scored.sum().clamp(min=1)
    return parts["switches"] + parts["rest"], {k: float(v.detach()) for k, v in parts.items()}


def save_projector(model: Projector, path: str, metadata: dict | None = None) -> None:
    """The weights in fp16 safetensors; the config (and ``metadata``) as JSON in its header."""
    import json

    from safetensors.torch import save_file

    state = {name: tensor.detach().to(torch.float16).contiguous().cpu()
             for name, tensor in model.state_dict().items()}
    header = {"config": json.dumps(model.config.to_dict()), **{k: json.dumps(v) for k, v in (metadata or {}).items()}}
    save_file(state, path, metadata=header)


def load_projector(path: str) -> tuple[Projector, dict]:
    """(the model in eval mode, fp32 on the CPU; the metadata written with it)."""
    import json

    from safetensors import safe_open
    from safetensors.torch import load_file

    with safe_open(path, framework="pt") as handle:
        header = handle.metadata() or {}
    config = ProjectorConfig.from_dict(json.loads(header["config"]))
    model = Projector(config)
    model.load_state_dict({k: v.float() for k, v in load_file(path).items()})
    model.eval()
    return model, {k: json.loads(v) for k, v in header.items() if k != "config"}
