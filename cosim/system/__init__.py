"""Components plus connections -> a checked graph (ports, sizes, units, loops)."""

from cosim.system.fmu_component import FmuComponent, group_ports
from cosim.system.graph import Component, Connection, PortRef, System, parse_connection, parse_ref

__all__ = ["Component", "Connection", "FmuComponent", "PortRef", "System", "group_ports",
           "parse_connection", "parse_ref"]
