"""The student network: normalized proprioceptive history -> temporal encoder -> MLP head -> action."""

import torch
from torch import nn

from pipeline.student.spec import StudentSpec


class TemporalConvEncoder(nn.Module):
    """1-D temporal convolutions over the history (as in Lee et al. 2020), then a linear projection."""

    def __init__(self, input_dim: int, history: int, channels: int, latent: int) -> None:
        super().__init__()
        layers, length, width = [], history, input_dim
        for kernel, stride in ((5, 1), (5, 2), (5, 2)):
            if length < kernel:
                break
            layers += [nn.Conv1d(width, channels, kernel, stride), nn.ELU()]
            length, width = (length - kernel) // stride + 1, channels
        self.convolutions = nn.Sequential(*layers)
        self.project = nn.Sequential(nn.Flatten(), nn.Linear(width * length, latent), nn.ELU())

    def forward(self, history: torch.Tensor) -> torch.Tensor:  # (B, H, P)
        return self.project(self.convolutions(history.transpose(1, 2)))


class GRUEncoder(nn.Module):
    """A GRU over the history; its last hidden state, projected."""

    def __init__(self, input_dim: int, channels: int, latent: int) -> None:
        super().__init__()
        self.gru = nn.GRU(input_dim, channels, batch_first=True)
        self.project = nn.Sequential(nn.Linear(channels, latent), nn.ELU())

    def forward(self, history: torch.Tensor) -> torch.Tensor:
        _, hidden = self.gru(history)
        return self.project(hidden[-1])


def mlp(sizes: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-2], sizes[1:-1], strict=True):
        layers += [nn.Linear(a, b), nn.ELU()]
    layers.append(nn.Linear(sizes[-2], sizes[-1]))
    return nn.Sequential(*layers)


class StudentNetwork(nn.Module):
    """Raw (un-normalized) history (B, H, P) -> action (B, 12). Normalization statistics are buffers, so the
    exported TorchScript module needs nothing else. `auxiliary(history)` predicts the (normalized)
    privileged observation from the same latent, for the optional auxiliary loss. `spec` (a plain
    attribute, not in the state dict) says what the input is: P = `spec.input_dim`, H = `spec.history_steps`."""

    LATENT = 64

    def __init__(
        self, spec: StudentSpec, encoder: str, channels: int, head_hidden: tuple[int, ...], privileged_dim: int,
        mean: torch.Tensor, std: torch.Tensor,
    ) -> None:
        super().__init__()
        self.spec = spec
        input_dim, history = spec.input_dim, spec.history_steps
        self.register_buffer("mean", mean.float().clone())
        self.register_buffer("std", std.float().clone())
        if encoder == "tcn":
            self.encoder: nn.Module = TemporalConvEncoder(input_dim, history, channels, self.LATENT)
        elif encoder == "gru":
            self.encoder = GRUEncoder(input_dim, channels, self.LATENT)
        else:
            raise ValueError(f"student.encoder must be 'tcn' or 'gru', got {encoder!r}")
        self.head = mlp([self.LATENT + input_dim, *head_hidden, 12])
        self.aux_head = nn.Linear(self.LATENT, privileged_dim)

    def _latent(self, history: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        normalized = (history - self.mean) / self.std
        return self.encoder(normalized), normalized[:, -1]

    def head_input(self, history: torch.Tensor) -> torch.Tensor:
        """What the MLP head reads: the encoder's latent and the normalized current observation."""
        latent, current = self._latent(history)
        return torch.cat([latent, current], dim=1)

    def forward(self, history: torch.Tensor) -> torch.Tensor:
        return self.head(self.head_input(history))

    def auxiliary(self, history: torch.Tensor) -> torch.Tensor:
        return self.aux_head(self._latent(history)[0])
