"""Python blocks: references, linear and nonlinear maps, triggers, faults, controllers."""

from cosim.blocks.base import Block, Param, Port, PortViews
from cosim.blocks.registry import all_blocks, block_class, register

__all__ = ["Block", "Param", "Port", "PortViews", "all_blocks", "block_class", "register"]
