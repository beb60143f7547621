# expect: the brazilian scene needs shape: disc
scene: brazilian
specimen:
  shape: rectangle
