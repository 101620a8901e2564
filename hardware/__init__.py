"""Real-robot drivers behind the `control.interfaces` Protocols, the serial protocol, firmware."""
