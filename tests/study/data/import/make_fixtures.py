#!/usr/bin/env python3
"""Writes the hand-made import fixtures byte by byte (kept for provenance; the .csv/.json files
beside it are the committed fixtures). Each file carries the download and spreadsheet quirks
listed in its comment below (the ones parse_mturk_batch_results reads, study/include/pdm/study/
mturk.h). Run from this folder."""

FIXED = ["HITId", "HITTypeId", "Title", "Description", "Keywords", "Reward", "CreationTime",
         "MaxAssignments", "RequesterAnnotation", "AssignmentDurationInSeconds",
         "AutoApprovalDelayInSeconds", "Expiration", "NumberOfSimilarHITs", "LifetimeInSeconds",
         "AssignmentId", "WorkerId", "AssignmentStatus", "AcceptTime", "SubmitTime",
         "AutoApprovalTime", "ApprovalTime", "RejectionTime", "RequesterFeedback",
         "WorkTimeInSeconds", "LifetimeApprovalRate", "Last30DaysApprovalRate",
         "Last7DaysApprovalRate"]
ITEMS = ["submissive", "withdrawn", "dominant", "confident"]
ANSWERS = sorted(["Answer." + f for f in
                  ["attention_passed", "attention_response", "age", "gender", "slot"] +
                  [f"r{k}_{x}" for k in (1, 2) for x in ["video"] + ITEMS + ["plays"]]])


def row(hit, aid, worker, status, accept, submit, work_s, slot, scenario, videos, ratings,
        attention, response, age, gender, feedback="", approval="", rejection=""):
    cells = {
        "HITId": hit, "HITTypeId": "3PDMTYPEFIXTURE", "Title": "Rate pedestrians in videos",
        "Description": 'Watch two videos; rate the "highlighted" pedestrian.',
        "Keywords": "video, rating, pedestrians", "Reward": "$0.50",
        "CreationTime": "Mon Mar 02 22:08:57 PST 2020", "MaxAssignments": "2",
        "RequesterAnnotation": "BatchId:4766792;OriginalHitTemplateId:920937340;",
        "AssignmentDurationInSeconds": "3600", "AutoApprovalDelayInSeconds": "259200",
        "Expiration": "Mon Mar 09 22:08:57 PDT 2020", "NumberOfSimilarHITs": "",
        "LifetimeInSeconds": "", "AssignmentId": aid, "WorkerId": worker,
        "AssignmentStatus": status, "AcceptTime": accept, "SubmitTime": submit,
        "AutoApprovalTime": "Thu Mar 05 22:30:00 PST 2020", "ApprovalTime": approval,
        "RejectionTime": rejection, "RequesterFeedback": feedback,
        "WorkTimeInSeconds": str(work_s), "LifetimeApprovalRate": "100% (8/8)",
        "Last30DaysApprovalRate": "67% (2/3)", "Last7DaysApprovalRate": "0% (0/0)",
        "Input.slot": str(slot), "Input.scenario": scenario, "Input.videos": ";".join(videos),
        "Answer.attention_passed": attention, "Answer.attention_response": response,
        "Answer.age": age, "Answer.gender": gender, "Answer.slot": str(slot)}
    for k, (video, values, plays) in enumerate(ratings, start=1):
        cells[f"Answer.r{k}_video"] = video
        for item, v in zip(ITEMS, values):
            cells[f"Answer.r{k}_{item}"] = v
        cells[f"Answer.r{k}_plays"] = plays
    return cells


def quote_all(v):
    return '"' + v.replace('"', '""') + '"'


def quote_min(v):
    return quote_all(v) if any(c in v for c in ',"\r\n') else v


RAW_HEADER = FIXED + ["Input.slot", "Input.scenario", "Input.videos"] + ANSWERS + ["Approve", "Reject"]

# Raw download: UTF-8 without BOM, every field quoted, CRLF, no newline after the last record,
# data rows two fields short (no Approve/Reject cells), Approved/Submitted/Rejected mixed, PST
# and PDT dates, commas and doubled quotes in cells, a free-text cell with a line break and one
# with `{}`, a duplicate worker (W1), a failed attention check (A2), an unanswered item (A5).
RAW_ROWS = [
    row("HIT1", "A1", "W1", "Approved", "Mon Mar 02 22:10:00 PST 2020", "Mon Mar 02 22:20:00 PST 2020",
        600, 1, "pass_through", ["PT-03", "PT-01"],
        [("PT-03", "2154", "1"), ("PT-01", "1254", "2")], "1", "agree", "34", "male",
        approval="Tue Mar 03 08:00:00 PST 2020"),
    row("HIT2", "A2", "W2", "Submitted", "Sun Mar 08 03:10:00 PDT 2020", "Sun Mar 08 03:25:30 PDT 2020",
        930, 2, "corridor", ["C-02", "C-05"],
        [("C-02", "3333", "1"), ("C-05", "5412", "1")], "0", "disagree", "{}", "female"),
    row("HIT3", "A3", "W3", "Rejected", "Mon Mar 02 23:00:00 PST 2020", "Mon Mar 02 23:02:00 PST 2020",
        120, 3, "standing_group", ["SG-04", "SG-07"],
        [("SG-04", "5555", "0"), ("SG-07", "5555", "0")], "1", "agree", "INDIA", "other",
        feedback='Answers did not match the check, "sorry".', rejection="Tue Mar 03 09:00:00 PST 2020"),
    row("HIT4", "A4", "W1", "Submitted", "Tue Mar 03 10:00:00 PST 2020", "Tue Mar 03 10:09:00 PST 2020",
        540, 4, "narrow_exit", ["NE-01", "NE-12"],
        [("NE-01", "4421", "1"), ("NE-12", "2245", "3")], "1", "agree", "34", "male"),
    row("HIT5", "A5", "W5", "Submitted", "Tue Mar 03 11:00:00 PST 2020", "Tue Mar 03 11:07:00 PST 2020",
        420, 5, "pass_through", ["PT-08", "PT-11"],
        [("PT-08", "3241", "1"), ("PT-11", "214 ", "1")], "1", 'I chose "agree"\r\nbecause, well', "51",
        "prefer not to say"),
]
for r in RAW_ROWS:
    r["Answer.r2_confident"] = r.get("Answer.r2_confident", "")
RAW_ROWS[4]["Answer.r2_confident"] = ""


def values(cells, header):
    return [cells.get(h, "") for h in header]


def fix_values(r):
    # The compact "2154" strings above are the four items in ITEMS order.
    for k in (1, 2):
        packed = r.get(f"Answer.r{k}_submissive", "")
        if len(packed) == 4:
            for item, ch in zip(ITEMS, packed):
                r[f"Answer.r{k}_{item}"] = "" if ch == " " else ch
    return r


def write_raw(path, rows):
    lines = [",".join(quote_all(h) for h in RAW_HEADER)]
    for r in rows:
        lines.append(",".join(quote_all(v) for v in values(fix_values(r), RAW_HEADER[:-2])))
    with open(path, "wb") as f:
        f.write("\r\n".join(lines).encode("utf-8"))


write_raw("batch_raw.csv", [dict(r) for r in RAW_ROWS])

# Spreadsheet re-save: UTF-8 BOM replaced by Windows-1252 bytes (no BOM is possible with them,
# so this file has none; batch_bom.csv has the BOM), minimal quoting, LF line ends, a pandas
# index column with an empty name first, Answer.* before Input.* in another order, full-width
# rows with empty Approve/Reject (`,,`), a trailing space in `$0.67 `.
RESAVED_HEADER = [""] + FIXED + list(reversed(ANSWERS)) + ["Input.videos", "Input.scenario", "Input.slot", "Approve", "Reject"]
resaved = [
    fix_values(row("HIT6", "A6", "W6", "Approved", "Wed Mar 04 09:00:00 PST 2020", "Wed Mar 04 09:10:00 PST 2020",
                   600, 6, "corridor", ["C-01", "C-09"],
                   [("C-01", "1155", "1"), ("C-09", "4422", "2")], "1", "agree", "27", "f\u00e9minin",
                   feedback="Thanks \u2013 good work", approval="Wed Mar 04 12:00:00 PST 2020")),
    fix_values(row("HIT1", "A7", "W7", "Submitted", "Wed Mar 04 10:00:00 PST 2020", "Wed Mar 04 10:05:00 PST 2020",
                   300, 1, "pass_through", ["PT-03", "PT-01"],
                   [("PT-03", "3345", "1"), ("PT-01", "2233", "1")], "1", "agree", "45", "male")),
]
for r in resaved:
    r["Reward"] = "$0.67 "
    r[""] = str(resaved.index(r))
lines = [",".join(quote_min(h) for h in RESAVED_HEADER)]
for r in resaved:
    lines.append(",".join(quote_min(v) for v in values(r, RESAVED_HEADER)))
with open("batch_resaved_cp1252.csv", "wb") as f:
    f.write(("\n".join(lines) + "\n").encode("cp1252"))

# BOM + minimal quoting, CRLF, one row (slot 2, another worker).
bom_row = fix_values(row("HIT2", "A9", "W9", "Approved", "Thu Mar 05 09:00:00 PST 2020", "Thu Mar 05 09:04:00 PST 2020",
                         240, 2, "corridor", ["C-02", "C-05"],
                         [("C-05", "2233", "1"), ("C-02", "4411", "1")], "1", "agree", "30", "male"))
lines = [",".join(quote_min(h) for h in RAW_HEADER)]
lines.append(",".join(quote_min(v) for v in values(bom_row, RAW_HEADER)))
with open("batch_bom.csv", "wb") as f:
    f.write(b"\xef\xbb\xbf" + ("\r\n".join(lines) + "\r\n").encode("utf-8"))

# Answers packed as JSON in Answer.taskAnswers (crowd-form layouts).
TASK_HEADER = FIXED + ["Input.slot", "Input.scenario", "Input.videos", "Answer.taskAnswers", "Approve", "Reject"]
task = row("HIT7", "A8", "W8", "Submitted", "Thu Mar 05 10:00:00 PST 2020", "Thu Mar 05 10:06:00 PST 2020",
           360, 7, "standing_group", ["SG-01", "SG-02"], [], "", "", "", "")
task["Answer.taskAnswers"] = ('[{"r1_video":"SG-01","r1_submissive":"2","r1_withdrawn":"2","r1_dominant":"4",'
                              '"r1_confident":"4","r1_plays":1,"r2_video":"SG-02","r2_submissive":5,'
                              '"r2_withdrawn":"4","r2_dominant":"1","r2_confident":"1","r2_plays":"2",'
                              '"attention_passed":true,"attention_response":"agree","age":"41",'
                              '"gender":"female","slot":"7"}]')
lines = [",".join(quote_all(h) for h in TASK_HEADER)]
lines.append(",".join(quote_all(v) for v in values(task, TASK_HEADER[:-2])))
with open("batch_taskanswers.csv", "wb") as f:
    f.write("\r\n".join(lines).encode("utf-8"))

# Bad inputs, each from the raw file with one defect.
raw = open("batch_raw.csv", "rb").read()
cut = raw.index(b'"Mon Mar 02 23:02:00')  # inside row 3
with open("bad_truncated_quote.csv", "wb") as f:
    f.write(raw[:cut + 8])  # ends inside a quoted field
line_starts = [i + 2 for i in range(len(raw)) if raw[i:i + 2] == b"\r\n"]
third = raw[line_starts[2]:line_starts[3] - 2]
fields_cut = third[:third.index(b',"agree"')]  # row cut at a field boundary
with open("bad_truncated_row.csv", "wb") as f:
    f.write(raw[:line_starts[2]] + fields_cut)
with open("bad_likert7.csv", "wb") as f:
    f.write(raw.replace(b'"HIT4","3PDMTYPEFIXTURE"', b'"HIT4","3PDMTYPEFIXTURE"', 1))
bad = [dict(r) for r in RAW_ROWS]
def variant(path, mutate, header=RAW_HEADER):
    rows = [fix_values(dict(r)) for r in RAW_ROWS]
    mutate(rows)
    lines = [",".join(quote_all(h) for h in header)]
    for r in rows:
        lines.append(",".join(quote_all(v) for v in values(r, header[:-2])))
    with open(path, "wb") as f:
        f.write("\r\n".join(lines).encode("utf-8"))
variant("bad_likert7.csv", lambda rows: rows[3].__setitem__("Answer.r2_dominant", "7"))
variant("bad_unknown_video.csv", lambda rows: rows[1].__setitem__("Answer.r1_video", "C-13"))
variant("bad_missing_column.csv", lambda rows: None,
        [h for h in RAW_HEADER if h != "Answer.r2_dominant"])
with open("bad_not_csv.png", "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x10")
with open("bad_not_csv.txt", "wb") as f:
    f.write(b"Dear requester,\nplease find my answers below.\n")
