# expect: scene: is required
specimen:
  width: 50 mm
