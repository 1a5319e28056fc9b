#!/usr/bin/env swipl
% A task controller for bas-session, in SWI-Prolog, over pipes (docs/protocol.md).
%
% The story of examples/controller.py, checked reply by reply: ann fetches a glass from the
% counter and puts it on the table, then a second actor, 'bob the 2nd' (a name that needs
% quoting), walks up to her.
%
%     swipl examples/controller.pl                          % runs python3 -m bas.cli.session
%     swipl examples/controller.pl -- .venv/bin/python -m bas.cli.session
%
% Exit status 0 when the story played as expected ("story done" is the last line), 1 with the
% reason otherwise. SWI-Prolog 8.5 or later (Debian and Ubuntu: apt-get install swi-prolog-nox).

:- use_module(library(process)).
:- use_module(library(readutil)).
:- use_module(library(lists)).
:- use_module(library(apply)).

:- initialization(main, main).

protocol("2").
step_frames(25).      % advance this many frames at a time while waiting for a callback
max_steps(40).        % and give up after this many steps

main(Argv0) :-
    exclude(==('--'), Argv0, Argv),
    session_command(Argv, Exe, Args),
    process_create(Exe, Args, [stdin(pipe(In)), stdout(pipe(Out)), process(Pid)]),
    set_stream(In, encoding(utf8)),
    set_stream(Out, encoding(utf8)),
    S = session(In, Out),
    (   catch(story(S), story_failed(Why), (report(Why), fail))
    ->  close(In),
        process_wait(Pid, Status),
        (   Status == exit(0)
        ->  format("story done~n")
        ;   report(session_exited(Status)), halt(1)
        )
    ;   catch(process_kill(Pid), _, true),
        halt(1)
    ).

report(Why) :- format(user_error, "controller.pl: ~q~n", [Why]).

session_command([], path(python3), ['-m', 'bas.cli.session']).
session_command([Exe0|Args], Exe, Args) :-
    (   sub_atom(Exe0, _, _, _, '/') -> Exe = Exe0 ; Exe = path(Exe0) ).

% -- the protocol ---------------------------------------------------------------------------

% send(+Session, +Command, -Events, -Final): one line out; the event lines and the final line
% back. The final line is the first that begins with the word ok or error: the reply's end.
send(session(In, Out), Command, Events, Final) :-
    format(In, "~w~n", [Command]),
    flush_output(In),
    read_reply(Out, Command, Events, Final).

read_reply(Out, Command, Events, Final) :-
    read_line_to_string(Out, Line),
    (   Line == end_of_file
    ->  throw(story_failed(no_final_line(Command)))
    ;   final_line(Line)
    ->  Events = [], Final = Line
    ;   event_line(Line)
    ->  Events = [Line|More], read_reply(Out, Command, More, Final)
    ;   throw(story_failed(unexpected_line(Command, Line)))
    ).

final_line("ok").
final_line(L) :- string_concat("ok ", _, L), !.
final_line(L) :- string_concat("error ", _, L).

event_line(L) :- string_concat("warning ", _, L), !.
event_line(L) :- string_concat("callback ", _, L).

% ok(+S, +Command, -Events, -Words): a command that must succeed; Words follow the ok.
ok(S, Command, Events, Words) :-
    send(S, Command, Events, Final),
    (   split_words(Final, ["ok"|Words]) -> true
    ;   throw(story_failed(expected_ok(Command, Final)))
    ).
ok(S, Command, Words) :- ok(S, Command, _, Words).

% error(+S, +Command, +Fragment): one error line, naming Fragment, and nothing else.
error(S, Command, Fragment) :-
    send(S, Command, Events, Final),
    (   Events == [], string_concat("error ", Message, Final), sub_string(Message, _, _, _, Fragment)
    ->  true
    ;   throw(story_failed(expected_one_error(Command, Fragment, Events, Final)))
    ).

% The words of a reply, split as a POSIX shell splits them ('...', "...", \x): the quoting the
% protocol writes on output is exactly the one it reads.
split_words(String, Words) :-
    string_codes(String, Codes),
    phrase(words(Words), Codes).

words([]) --> blanks, end, !.
words([W|Ws]) --> blanks, word(W), words(Ws).

word(W) --> part(C0), parts(C1), { append(C0, C1, Cs), string_codes(W, Cs) }.

parts(Cs) --> part(C0), !, parts(C1), { append(C0, C1, Cs) }.
parts([]) --> [].

part(Cs) --> [39], !, single_quoted(Cs).          % '...': literal
part(Cs) --> [34], !, double_quoted(Cs).          % "...": \ escapes
part([C|Cs]) --> plain(C), plain_rest(Cs).

plain_rest([C|Cs]) --> plain(C), !, plain_rest(Cs).
plain_rest([]) --> [].

plain(C) --> [92], !, [C].
plain(C) --> [C], { \+ code_type(C, space), C \== 39, C \== 34 }.

single_quoted([]) --> [39], !.
single_quoted([C|Cs]) --> [C], single_quoted(Cs).

double_quoted([]) --> [34], !.
double_quoted([C|Cs]) --> [92], !, [C], double_quoted(Cs).
double_quoted([C|Cs]) --> [C], double_quoted(Cs).

blanks --> [C], { code_type(C, space) }, !, blanks.
blanks --> [].

end([], []).

rest(Cs, Cs, []).

% callback(+Line, -cb(Process, Actor, Skill, Frame, Status, Reason)): REASON is free text.
callback(Line, cb(P, Actor, Skill, F, Status, Reason)) :-
    string_codes(Line, Codes),
    phrase(( blanks, word("callback"), blanks, word(PS), blanks, word(Actor), blanks,
             word(Skill), blanks, word(FS), blanks, word(Status), blanks, rest(RC) ), Codes),
    number_string(P, PS),
    number_string(F, FS),
    string_codes(Reason, RC).

% A name quoted for a command line, as shlex.quote does it.
quote(Name, Quoted) :-
    atomic_list_concat(Parts, '\'', Name),
    atomic_list_concat(Parts, '\'"\'"\'', Inner),
    format(string(Quoted), "'~w'", [Inner]).

% "key=value" words as Key-Value pairs.
fields(Words, Pairs) :- maplist(field, Words, Pairs).
field(W, K-V) :-
    sub_string(W, B, 1, A, "="), !,
    sub_string(W, 0, B, _, K),
    sub_string(W, _, A, 0, V).

expect(Goal, What) :- ( call(Goal) -> true ; throw(story_failed(What)) ).

% start_skill(+S, +Command, -Process, -End): End is none while the end is not known.
start_skill(S, Command, P, End) :-
    ok(S, Command, Events, Words),
    expect(Events == [], failed_at_once(Command, Events)),
    (   Words = ["process", PS|Rest] -> number_string(P, PS) ; throw(story_failed(Command-Words)) ),
    (   Rest = ["end", ES] -> number_string(End, ES) ; End = none ).

% wait_for(+S, +Actor, +Process, -Callback, -Now): advance until the callback of Process comes.
wait_for(S, Actor, P, Cb, Now) :-
    max_steps(K),
    wait_for(S, Actor, P, K, Cb, Now).

wait_for(_, Actor, P, 0, _, _) :- !,
    throw(story_failed(no_callback(Actor, P))).
wait_for(S, Actor, P, K, Cb, Now) :-
    step_frames(N),
    format(string(Advance), "advance ~d", [N]),
    ok(S, Advance, Events, [NowS]),
    number_string(Now0, NowS),
    (   member(L, Events), string_concat("callback ", _, L),
        callback(L, C), C = cb(P, Actor, _, _, _, _)
    ->  Cb = C, Now = Now0
    ;   K1 is K - 1,
        wait_for(S, Actor, P, K1, Cb, Now)
    ).

% -- the story -------------------------------------------------------------------------------

story(S) :-
    ok(S, "version", [V|_]),
    protocol(Want),
    expect(V == Want, protocol(V, Want)),
    ok(S, "init fps=25", ["25"]),
    error(S, "init", "reset"),                  % a session is open
    ok(S, "frame", ["0"]),

    ok(S, "create prop counter counter x=2 z=0", []),
    ok(S, "create prop glass1 glass x=1.8 z=0.1 on=counter", []),
    ok(S, "create prop table1 table x=-1 z=2", []),
    ok(S, "create actor ann", []),
    ok(S, "prop glass1", G0), fields(G0, F0),
    memberchk("y"-Y0, F0), number_string(Y0n, Y0),
    expect(Y0n > 1.0, glass_not_on_the_counter(G0)),

    % ann fetches the glass
    start_skill(S, "skill ann pick_up glass1", P1, End1),
    wait_for(S, "ann", P1, cb(_, _, Skill1, F1, Status1, Why1), Now1),
    expect(Status1-Skill1 == "ok"-"pick_up", pick_up_failed(Why1)),
    expect((End1 == none ; End1 =:= F1), wrong_end(pick_up, End1, F1)),
    expect(F1 < Now1, callback_after_its_frame(F1, Now1)),
    ok(S, "holding ann", H1),
    expect(memberchk("r_hand=glass1", H1), not_holding(H1)),
    format(string(Q1), "process ann ~d", [P1]),
    ok(S, Q1, PW1), fields(PW1, PF1),
    expect(memberchk("state"-"ok", PF1), process_state(PW1)),

    % and serves it on the table
    start_skill(S, "skill ann put_down glass1 table1", P2, _),
    wait_for(S, "ann", P2, cb(_, _, _, _, Status2, Why2), _),
    expect(Status2 == "ok", put_down_failed(Why2)),
    ok(S, "prop glass1", G2), fields(G2, F2),
    memberchk("held_by"-Holder, F2), memberchk("y"-Y2, F2), number_string(Y2n, Y2),
    expect((Holder == "", abs(Y2n - 0.75) < 0.001), glass_not_on_the_table(G2)),
    ok(S, "holding ann", []),

    % a second actor walks up to her
    Bob = "bob the 2nd",
    quote(Bob, QBob),
    format(string(C3), "create actor ~w x=-3 z=-2 facing=45", [QBob]),
    ok(S, C3, []),
    ok(S, "actors", Actors),
    expect(Actors == ["ann", Bob], actors(Actors)),
    format(string(C4), "skill ~w walk_to ann", [QBob]),
    start_skill(S, C4, P4, End4),
    expect(End4 == none, walk_end_known_too_early(End4)),
    wait_for(S, Bob, P4, cb(_, Actor4, _, _, Status4, Why4), Now4),
    expect((Status4 == "ok", Actor4 == Bob), walk_failed(Actor4, Why4)),
    format(string(C5), "near ~w ann 1.0", [QBob]),
    ok(S, C5, ["yes"]),

    % a mistake costs one error line, and the session goes on
    error(S, "where nobody", "nobody"),
    error(S, "create prop w widget", "widget"),
    number_string(Now4, NowS),
    ok(S, "frame", [NowS]),
    ok(S, "finish", [NowS]).
