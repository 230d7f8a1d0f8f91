"""Output: VTK XML PolyData frames and ParaView series."""
