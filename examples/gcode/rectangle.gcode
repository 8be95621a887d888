; rectangle.gcode: 40 x 20 mm rectangle with sharp corners, three loops at 10 mm/s (F600)
; stepflex example (hand-written), centred at (150, 150) mm, counter-clockwise, relative E (M83).
; Bead 0.4 x 0.2 mm from 1.75 mm filament: 0.03326 mm of filament per mm of path.
G21 ; millimetres
G90 ; absolute positions
M83 ; relative extrusion
G28 ; home all axes
G0 Z0.2 F300
G0 X130 Y140 F600 ; travel to the first corner
;LAYER:0
;TYPE:Outer wall
G1 F600
; loop 1
G1 X170 Y140 E1.33041
G1 X170 Y160 E0.66520
G1 X130 Y160 E1.33041
G1 X130 Y140 E0.66520
; loop 2
G1 X170 Y140 E1.33041
G1 X170 Y160 E0.66520
G1 X130 Y160 E1.33041
G1 X130 Y140 E0.66520
; loop 3
G1 X170 Y140 E1.33041
G1 X170 Y160 E0.66520
G1 X130 Y160 E1.33041
G1 X130 Y140 E0.66520
G0 Z5 F300
M84 ; motors off
