# examples/Makefile: the GPMGM pipeline on the project's embedded example through the make fragment
# ../pipeline/gpmgm.mk (read its header for the targets and variables).
#
#   make -C examples                     clips, every stage's model, transition BVHs, plots
#   make -C examples -j4 RUN='srun -N1 -n1'    each stage as a Slurm job
#   touch examples/out/jog.bvh && make -C examples    reruns everything from fit
#
# Outputs go to out/pipeline/ (ignored by git): fit.xml .. refit.xml (the final model),
# clips/*.bvh + clips/index.tsv, latent.svg, strip.svg and composed-strip.svg (when `gpmgm plot` is
# in the binary), composed.bvh + composed.tsv and report.html.

GPMGM ?= ../build/gpmgm
ACTIONS ?= actions.txt
OUT ?= out/pipeline
# Small settings so the example runs in well under a minute on one core; --loops for compose.
GPMGM_FLAGS ?= -S 15 --max-per-pair 2 --k-nearest 6 --loops
GPMGM_FIT_FLAGS ?= --iters 100
# The example runs the binary this tree just built: a rebuilt gpmgm reruns every stage, so the
# outputs are never an older binary's beside a newer eval (demo.sh always reruns eval).
GPMGM_DEPS ?= $(GPMGM)

GPMGM_HAVE_PLOT := $(shell $(GPMGM) help plot >/dev/null 2>&1 && echo yes)
PLOTS = $(if $(GPMGM_HAVE_PLOT),$(OUT)/latent.svg $(OUT)/strip.svg)

.PHONY: all plots author clean
all: gpmgm-all plots author

include ../pipeline/gpmgm.mk

# The embedded clips, made when missing (the same commands as examples/demo.sh).
out/walk.bvh:
	@mkdir -p $(@D)
	$(gpmgm_q)$(GPMGM) synth --action walk --seconds 4 --fps 30 --seed 1 -o $@
out/jog.bvh:
	@mkdir -p $(@D)
	$(gpmgm_q)$(GPMGM) synth --action jog --seconds 4 --fps 30 --seed 2 --start 150,0 -o $@

plots: $(PLOTS)
# The final model keeps only the kept paths' candidates; the project stage's file has them all.
$(OUT)/latent.svg: $(GPMGM_MODEL) $(OUT)/project.xml
	$(gpmgm_q)$(GPMGM) plot $< --latent $@ --candidates-from $(OUT)/project.xml
# The strip draws the clip as export wrote it (the feet after the cleanup).
$(OUT)/strip.svg: $(GPMGM_MODEL) $(GPMGM_INDEX)
	$(gpmgm_q)$(GPMGM) plot $< --strip $@ --path 1 -d $(OUT)/clips

# Authoring: a clip composed from an action script (its timing report .tsv is written last: the
# target), then the page showing every transition and the composed clip moving. Walk / jog / walk:
# a return (where the walk -> jog transition enters the jog after the jog -> walk one leaves it, it
# goes on through the jog's loop prune keeps for that).
# Other settings (GPMGM_FLAGS) may keep no loop that makes the return: then compose refuses it,
# naming the step, and the demo composes COMPOSE_FALLBACK instead.
COMPOSE_SCRIPT ?= walk 3s, jog 4s, walk 3s
COMPOSE_FALLBACK ?= jog 2s, walk 4s
author: $(OUT)/report.html $(if $(GPMGM_HAVE_PLOT),$(OUT)/composed-strip.svg)
$(OUT)/composed.tsv: $(GPMGM_MODEL) Makefile
	$(gpmgm_q)$(GPMGM) compose $< --script "$(COMPOSE_SCRIPT)" -o $(OUT)/composed.bvh || \
	    $(GPMGM) compose $< --script "$(COMPOSE_FALLBACK)" -o $(OUT)/composed.bvh
$(OUT)/report.html: $(GPMGM_MODEL) $(GPMGM_INDEX) $(OUT)/composed.tsv
	$(gpmgm_q)$(GPMGM) report $< -d $(OUT)/clips --clip $(OUT)/composed.bvh -o $@
# The composed clip's pose strip: a figure every 0.2 s, 2 s to a row.
$(OUT)/composed-strip.svg: $(GPMGM_MODEL) $(OUT)/composed.tsv
	$(gpmgm_q)$(GPMGM) plot $< --strip $@ --clip $(OUT)/composed.bvh --every 6

clean: gpmgm-clean
	rm -f $(OUT)/latent.svg $(OUT)/strip.svg $(OUT)/composed.bvh $(OUT)/composed.tsv $(OUT)/report.html \
	    $(OUT)/composed-strip.svg
