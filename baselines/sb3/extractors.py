"""A small CNN features extractor for the env's 88 x 60 pixel observations.

SB3's default ``NatureCNN`` was made for 84 x 84 Atari frames: its first 8 x 8 stride-4
kernel turns a 60-row image into 14 rows at once, and a ball a few pixels wide far away
falls between its strides. :class:`SmallCNN` downsamples gently instead (5 x 5, then two
3 x 3, each stride 2): for the shipped 60 x 88 view its feature maps are 28 x 42,
13 x 20 and 6 x 9. :class:`SmallCombinedExtractor` does the same for
``observation_mode="pixels_pan"`` (the image through :class:`SmallCNN`, the pan angle
appended as it is).

Use with ``PPO("CnnPolicy", env, policy_kwargs={"features_extractor_class": SmallCNN})``
on ``observation_mode="pixels"`` (``baselines/sb3/ppo_pixels.yml``); the YAML names the class
by its dotted path, which :func:`resolve_policy_kwargs` imports.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3.common.preprocessing import get_flattened_obs_dim, is_image_space
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

__all__ = ["SmallCNN", "SmallCombinedExtractor", "resolve_policy_kwargs"]

_CLASS_KEYS = ("features_extractor_class",)
"""``policy_kwargs`` entries that name a class by dotted path in a YAML file."""


class SmallCNN(BaseFeaturesExtractor):
    """Three stride-2 convolutions and a linear layer, for images of a few dozen pixels.

    Args:
        observation_space: A channel-first image ``Box`` (SB3 transposes the env's
            channel-last images before the policy sees them).
        features_dim: Size of the output features.
        channels: Output channels of the three convolutions.
    """

    def __init__(
        self,
        observation_space: gym.spaces.Box,
        features_dim: int = 128,
        channels: tuple[int, int, int] = (16, 32, 32),
    ) -> None:
        super().__init__(observation_space, features_dim)
        first, second, third = channels
        self.cnn = nn.Sequential(
            nn.Conv2d(observation_space.shape[0], first, kernel_size=5, stride=2),
            nn.ReLU(),
            nn.Conv2d(first, second, kernel_size=3, stride=2),
            nn.ReLU(),
            nn.Conv2d(second, third, kernel_size=3, stride=2),
            nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():  # the flattened size, from one forward pass (as NatureCNN)
            sample = torch.as_tensor(observation_space.sample()[None]).float()
            n_flatten = self.cnn(sample).shape[1]
        self.linear = nn.Sequential(nn.Linear(n_flatten, features_dim), nn.ReLU())

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        """Features of a batch of (already normalised) channel-first images."""
        return self.linear(self.cnn(observations))


class SmallCombinedExtractor(BaseFeaturesExtractor):
    """SB3's ``CombinedExtractor`` with :class:`SmallCNN` for the image entries.

    Image entries go through their own :class:`SmallCNN`, the others (the pan angle) are
    flattened; the features are concatenated.

    Args:
        observation_space: A ``Dict`` space, e.g. ``observation_mode="pixels_pan"``'s.
        cnn_output_dim: Features of each image entry.
    """

    def __init__(self, observation_space: gym.spaces.Dict, cnn_output_dim: int = 128) -> None:
        super().__init__(observation_space, features_dim=1)
        extractors: dict[str, nn.Module] = {}
        total = 0
        for key, subspace in observation_space.spaces.items():
            if is_image_space(subspace):
                assert isinstance(subspace, gym.spaces.Box)
                extractors[key] = SmallCNN(subspace, features_dim=cnn_output_dim)
                total += cnn_output_dim
            else:
                extractors[key] = nn.Flatten()
                total += get_flattened_obs_dim(subspace)
        self.extractors = nn.ModuleDict(extractors)
        self._features_dim = total

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        """Concatenated features of every entry."""
        return torch.cat([net(observations[key]) for key, net in self.extractors.items()], dim=1)


def resolve_policy_kwargs(policy_kwargs: dict[str, Any] | None) -> dict[str, Any]:
    """``policy_kwargs`` from a YAML file with dotted class paths imported.

    Args:
        policy_kwargs: E.g. ``{"features_extractor_class": "baselines.sb3.extractors.SmallCNN"}``.

    Returns:
        A copy with each ``features_extractor_class`` string replaced by the class.

    Raises:
        ValueError: If such a string is not a dotted ``module.Class`` path.
    """
    resolved = dict(policy_kwargs or {})
    for key in _CLASS_KEYS:
        value = resolved.get(key)
        if isinstance(value, str):
            module, _, name = value.rpartition(".")
            if not module:
                raise ValueError(f"policy_kwargs[{key!r}] must be a dotted path, got {value!r}")
            resolved[key] = getattr(import_module(module), name)
    return resolved
