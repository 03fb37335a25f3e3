# Reference fits for tests/regression/rater_models_r_test.cpp: lme4::lmer (REML) and
# ordinal::clmm (Laplace) on the cells the test writes. Usage:
#   Rscript rater_models_reference.R cells.csv out.csv [lmm|clmm|both]
# cells.csv: rater,video,x1..x5,d,submissive,withdrawn,dominant,confident (one row per rater
# and video). out.csv: name,value.
args <- commandArgs(trailingOnly = TRUE)
which <- if (length(args) >= 3) args[3] else "both"
suppressPackageStartupMessages({
  library(lme4)
  library(ordinal)
})
cells <- read.csv(args[1])
cells$rater <- factor(cells$rater)
cells$video <- factor(cells$video)
out <- data.frame(name = character(0), value = numeric(0))
add <- function(name, value) out <<- rbind(out, data.frame(name = name, value = value))

if (which %in% c("lmm", "both")) {
  # Tight optimiser tolerances so that the reference is converged well below the test's 1e-4.
  control <- lmerControl(optimizer = "nloptwrap",
                         optCtrl = list(xtol_abs = 1e-12, ftol_abs = 1e-14, maxeval = 10000),
                         check.conv.grad = .makeCC("warning", tol = 1e-6))
  lmm <- lmer(d ~ 0 + x1 + x2 + x3 + x4 + x5 + (1 | rater) + (1 | video), data = cells,
              REML = TRUE, control = control)
  fe <- fixef(lmm)
  se <- sqrt(diag(as.matrix(vcov(lmm))))
  for (k in 1:5) {
    add(paste0("lmm_beta", k), fe[[k]])
    add(paste0("lmm_se", k), se[[k]])
  }
  vc <- as.data.frame(VarCorr(lmm))
  add("lmm_var_rater", vc$vcov[vc$grp == "rater"])
  add("lmm_var_video", vc$vcov[vc$grp == "video"])
  add("lmm_var_residual", vc$vcov[vc$grp == "Residual"])
  add("lmm_reml", REMLcrit(lmm))
}

if (which %in% c("clmm", "both")) {
  # Long form: four answers per cell, Submissive and Withdrawn reversed (6 - y).
  long <- rbind(
    data.frame(rater = cells$rater, x1 = cells$x1, x2 = cells$x2, x3 = cells$x3, x4 = cells$x4,
               x5 = cells$x5, y = 6 - cells$submissive),
    data.frame(rater = cells$rater, x1 = cells$x1, x2 = cells$x2, x3 = cells$x3, x4 = cells$x4,
               x5 = cells$x5, y = 6 - cells$withdrawn),
    data.frame(rater = cells$rater, x1 = cells$x1, x2 = cells$x2, x3 = cells$x3, x4 = cells$x4,
               x5 = cells$x5, y = cells$dominant),
    data.frame(rater = cells$rater, x1 = cells$x1, x2 = cells$x2, x3 = cells$x3, x4 = cells$x4,
               x5 = cells$x5, y = cells$confident))
  long$y <- factor(long$y, levels = 1:5, ordered = TRUE)
  ord <- clmm(y ~ x1 + x2 + x3 + x4 + x5 + (1 | rater), data = long, link = "logit",
              nAGQ = 1, Hess = FALSE)
  for (k in 1:5) add(paste0("clmm_beta", k), ord$beta[[k]])
  for (k in 1:4) add(paste0("clmm_alpha", k), ord$alpha[[k]])
  add("clmm_rater_sd", as.numeric(ord$ST[[1]]))
  add("clmm_loglik", as.numeric(logLik(ord)))
}
write.csv(out, args[2], row.names = FALSE)
