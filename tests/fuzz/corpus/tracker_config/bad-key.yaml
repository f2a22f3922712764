grid:
  alpah: 0.1
