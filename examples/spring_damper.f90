! spring_damper.f90: the box on a spring and damper of spring_damper.c, from Fortran 2018 through
! iso_c_binding: the C API (fsi_coupling.h) needs no C or C++ glue. Each C function is declared
! once in the interface block below; arrays pass by address, the handle is a type(c_ptr).
!   m z'' = F_z(fluid) - k z - c z' + m g_z        (z: displacement from the rest length)
program spring_damper_f90
  use, intrinsic :: iso_c_binding
  use, intrinsic :: iso_fortran_env, only: error_unit, output_unit
  implicit none
  interface
    integer(c_int) function fsi_structure_open(argc, argv, solver, own_dt, out) bind(C)
      import :: c_int, c_ptr, c_char, c_double
      integer(c_int), value :: argc
      type(c_ptr), intent(in) :: argv(*)
      character(kind=c_char), intent(in) :: solver(*)
      real(c_double), value :: own_dt
      type(c_ptr), intent(out) :: out
    end function
    integer(c_int) function fsi_case_double(s, key, fallback, value) bind(C)
      import :: c_int, c_ptr, c_char, c_double
      type(c_ptr), value :: s, fallback
      character(kind=c_char), intent(in) :: key(*)
      real(c_double), intent(out) :: value
    end function
    integer(c_int) function fsi_case_vector(s, key, n, fallback, values) bind(C)
      import :: c_int, c_ptr, c_char, c_double, c_size_t
      type(c_ptr), value :: s, fallback
      character(kind=c_char), intent(in) :: key(*)
      integer(c_size_t), value :: n
      real(c_double), intent(out) :: values(*)
    end function
    integer(c_int) function fsi_structure_handshake(s, nodes, cells, ncells) bind(C)
      import :: c_int, c_ptr, c_int32_t
      type(c_ptr), value :: s
      integer(c_int32_t), value :: nodes, ncells
      integer(c_int32_t), intent(in) :: cells(*)
    end function
    integer(c_int) function fsi_structure_exchange(s, x, v, f, dt) bind(C)
      import :: c_int, c_ptr, c_double
      type(c_ptr), value :: s
      real(c_double), intent(in) :: x(*), v(*)
      real(c_double), intent(out) :: f(*), dt
    end function
    real(c_double) function fsi_structure_time(s) bind(C)
      import :: c_ptr, c_double
      type(c_ptr), value :: s
    end function
    integer(c_int) function fsi_structure_goodbye(s) bind(C)
      import :: c_int, c_ptr
      type(c_ptr), value :: s
    end function
    subroutine fsi_structure_fail(s, why) bind(C)
      import :: c_ptr
      type(c_ptr), value :: s, why
    end subroutine
    subroutine fsi_structure_close(s) bind(C)
      import :: c_ptr
      type(c_ptr), value :: s
    end subroutine
    type(c_ptr) function fsi_last_error() bind(C)
      import :: c_ptr
    end function
    type(c_ptr) function fsi_structure_out_dir(s) bind(C)
      import :: c_ptr
      type(c_ptr), value :: s
    end function
  end interface
  integer(c_int), parameter :: FSI_OK = 0, FSI_FINISHED = 1
  real(c_double), parameter :: pi = 3.14159265358979323846_c_double
  integer(c_int32_t), parameter :: cells(8) = [0, 1, 2, 3, 4, 5, 6, 7]  ! one hexahedron
  integer, parameter :: corner(3, 8) = reshape([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, &
                                                0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1], [3, 8])
  character(kind=c_char, len=4096), allocatable, target :: args(:)
  type(c_ptr), allocatable :: argv(:)
  real(c_double), target :: zero = 0, down(3) = [0.0_c_double, 0.0_c_double, -9.8_c_double]
  real(c_double) :: m, k, c, center(3), edges(3), g(3), x0(24), x(24), v(24), f(24)
  real(c_double) :: z, w, dt, own_dt, h, a0, fz
  type(c_ptr) :: s
  integer(c_int) :: rc
  integer :: i, d, n, l, argc, ts

  ! The command line as C strings (argv[0] is the program), --help answered here.
  argc = command_argument_count() + 1
  allocate(args(argc), argv(argc + 1))
  do i = 1, argc
    call get_command_argument(i - 1, args(i), l)
    if (args(i)(1:l) == "--help" .or. args(i)(1:l) == "-h") then
      write (output_unit, '(a)') "usage: spring_damper_f90 CASE.toml [--out DIR] [--set key=value ...]" &
        // " [--endpoint URL]", "A box on a vertical spring and damper (examples/spring_damper.c)."
      stop
    end if
    args(i)(l + 1:l + 1) = c_null_char
    argv(i) = c_loc(args(i))
  end do
  argv(argc + 1) = c_null_ptr

  rc = fsi_structure_open(argc, argv, "spring_damper_f90"//c_null_char, 0.0_c_double, s)
  if (rc == FSI_OK) rc = fsi_case_double(s, "structure.mass"//c_null_char, c_null_ptr, m)
  if (rc == FSI_OK) rc = fsi_case_double(s, "structure.stiffness"//c_null_char, c_null_ptr, k)
  if (rc == FSI_OK) rc = fsi_case_double(s, "structure.damping"//c_null_char, c_loc(zero), c)
  if (rc == FSI_OK) rc = fsi_case_vector(s, "structure.center"//c_null_char, 3_c_size_t, &
                                         c_null_ptr, center)
  if (rc == FSI_OK) rc = fsi_case_vector(s, "structure.size"//c_null_char, 3_c_size_t, &
                                         c_null_ptr, edges)
  if (rc == FSI_OK) rc = fsi_case_vector(s, "gravity"//c_null_char, 3_c_size_t, c_loc(down), g)
  if (rc /= FSI_OK) call stop_on(rc)
  do i = 1, 8
    do d = 1, 3
      x0(3*(i - 1) + d) = center(d) + (corner(d, i) - 0.5_c_double)*edges(d)
    end do
  end do
  x = x0
  v = 0
  z = 0
  w = 0
  own_dt = 2*pi*sqrt(m/k)/200  ! 1/200 of the period; longer windows are subcycled
  rc = fsi_structure_handshake(s, 8_c_int32_t, cells, 1_c_int32_t)
  if (rc /= FSI_OK) call stop_on(rc)

  open (newunit=ts, file=c_string(fsi_structure_out_dir(s))//"/timeseries.csv", status="replace")
  write (ts, '(a)') "t,z,vz,Fz"
  write (ts, '(g0.17,3(",",g0.17))') 0.0_c_double, z, w, 0.0_c_double
  do
    rc = fsi_structure_exchange(s, x, v, f, dt)
    if (rc /= FSI_OK) exit
    fz = 0
    do i = 3, 24, 3
      fz = fz + f(i)
    end do
    n = ceiling(dt/own_dt - 1e-9_c_double)
    h = dt/n
    do i = 1, n  ! velocity Verlet, as spring_damper.c
      a0 = (fz - k*z - c*w)/m + g(3)
      z = z + h*w + 0.5_c_double*h*h*a0
      w = w + 0.5_c_double*h*(a0 + (fz - k*z - c*(w + h*a0))/m + g(3))
    end do
    x(3:24:3) = x0(3:24:3) + z
    v(3:24:3) = w
    write (ts, '(g0.17,3(",",g0.17))') fsi_structure_time(s), z, w, fz
  end do
  close (ts)
  if (rc == FSI_FINISHED) rc = fsi_structure_goodbye(s)
  if (rc /= FSI_OK) call stop_on(rc)
  call fsi_structure_close(s)

contains

  ! A NUL-terminated C string as a Fortran string.
  function c_string(p) result(str)
    type(c_ptr), intent(in) :: p
    character(len=:), allocatable :: str
    character(kind=c_char), pointer :: chars(:)
    integer :: j
    call c_f_pointer(p, chars, [65536])
    j = 0
    do while (chars(j + 1) /= c_null_char)
      j = j + 1
    end do
    allocate (character(len=j) :: str)
    do j = 1, len(str)
      str(j:j) = chars(j)
    end do
  end function

  ! One line on stderr and the project's exit code: 2 bad input, 1 a run-time failure.
  subroutine stop_on(code)
    integer(c_int), intent(in) :: code
    write (error_unit, '(a)') "spring_damper_f90: error: "//c_string(fsi_last_error())
    call fsi_structure_fail(s, fsi_last_error())
    call fsi_structure_close(s)
    if (code == -2 .or. code == -3) stop 2, quiet=.true.
    stop 1, quiet=.true.
  end subroutine

end program
