name: continuous
description: the defaults with continuous collision checking on (a body crossing a robot between two ticks collides)
collisions:
  continuous: true
