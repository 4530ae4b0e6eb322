design:
	meta:
		upper: Shirt
