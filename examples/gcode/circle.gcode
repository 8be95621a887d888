; circle.gcode: ten full G2 circles (centre given by I/J)
; stepflex example (hand-written): the paper's circle (Okabe, COBEM 2011), diameter 20 mm
; centred at (150, 150) mm, ten turns at 10 mm/s (F600), with extrusion (relative E, M83).
; Bead 0.4 x 0.2 mm from 1.75 mm filament: 0.03326 mm of filament per mm of path.
G21 ; millimetres
G90 ; absolute positions
M83 ; relative extrusion
G28 ; home all axes
G0 Z0.2 F300
G0 X160 Y150 F600 ; travel to the start point (x0 + R, y0)
;LAYER:0
;TYPE:Outer wall
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 1
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 2
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 3
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 4
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 5
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 6
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 7
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 8
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 9
G2 X160 Y150 I-10 J0 E2.08980 F600 ; turn 10
G0 Z5 F300
M84 ; motors off
